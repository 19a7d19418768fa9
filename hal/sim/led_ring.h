// led_ring.h - the ring of 850 nm LEDs around the cameras, and the uneven light it casts.
//
// Each LED is a point source with a narrow beam (intensity cos^m of the angle off its axis),
// its own small aiming error and brightness spread. The irradiance on a surface point is the sum
// over LEDs of I * cos^m(off-axis) * max(0, n.l) / r^2, normalised so that a surface facing the
// rig at the aim point receives 1.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "hal/sim/sim_random.h"

namespace vl::sim {

struct Led {
    cv::Vec3d position; // world (left camera) frame, mm
    cv::Vec3d axis;     // unit beam axis
    double intensity = 1;
    int exponent = 15; // beam cos^m (integer: a few multiplications, not pow())
};

class LedRing {
public:
    LedRing() = default;
    // A ring centred at `centre` in the plane normal to `forward`, aimed at `aim`.
    static LedRing generate(const cv::Vec3d& centre, const cv::Vec3d& forward,
                            const cv::Vec3d& right, const cv::Vec3d& aim, SimRandom& rng);

    [[nodiscard]] double irradiance(const cv::Vec3d& p, const cv::Vec3d& n) const;
    [[nodiscard]] const cv::Vec3d& centroid() const { return centroid_; }
    [[nodiscard]] const std::vector<Led>& leds() const { return leds_; }

private:
    std::vector<Led> leds_;
    cv::Vec3d centroid_;
};

// x^n for n >= 0 by squaring.
double intPow(double x, int n);

} // namespace vl::sim
