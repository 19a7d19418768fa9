// led_ring.cpp - LED placement with aiming and brightness errors; irradiance sum.
#include "hal/sim/led_ring.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vl::sim {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
} // namespace

double intPow(double x, int n) {
    double r = 1;
    for (; n > 0; n >>= 1, x *= x)
        if (n & 1)
            r *= x;
    return r;
}

LedRing LedRing::generate(const cv::Vec3d& centre, const cv::Vec3d& forward, const cv::Vec3d& right,
                          const cv::Vec3d& aim, SimRandom& rng) {
    LedRing ring;
    const cv::Vec3d up = forward.cross(right);
    const int counts[3] = {24, 30, 36};
    const int n = counts[rng.uniformInt(0, 2)];
    const double radius = rng.uniform(40, 55);
    const int exponent = rng.uniformInt(10, 18);
    const double phase = rng.uniform(0, 2 * std::numbers::pi);
    for (int i = 0; i < n; ++i) {
        Led led;
        const double a = phase + 2 * std::numbers::pi * i / n + rng.normal(0, 0.5 * kDeg);
        led.position = centre + radius * (std::cos(a) * right + std::sin(a) * up);
        // Aiming error of a hand-soldered board: a few degrees.
        const double ex = rng.normal(0, 3 * kDeg);
        const double ey = rng.normal(0, 3 * kDeg);
        led.axis = cv::normalize(cv::normalize(aim - led.position) + ex * right + ey * up);
        led.intensity = std::clamp(rng.normal(1.0, 0.12), 0.6, 1.4);
        led.exponent = exponent;
        ring.leds_.push_back(led);
        ring.centroid_ += led.position / n;
    }
    // Normalise: a surface facing the ring at the aim point receives 1.
    const cv::Vec3d facing = cv::normalize(ring.centroid_ - aim);
    const double e = ring.irradiance(aim, facing);
    for (Led& led : ring.leds_)
        led.intensity /= e;
    return ring;
}

double LedRing::irradiance(const cv::Vec3d& p, const cv::Vec3d& n) const {
    double e = 0;
    for (const Led& led : leds_) {
        const cv::Vec3d d = led.position - p;
        const double r2 = d.dot(d);
        const double inv = 1.0 / std::sqrt(r2);
        const double cosSurface = n.dot(d) * inv;
        if (cosSurface <= 0)
            continue;
        const double cosBeam = -led.axis.dot(d) * inv;
        if (cosBeam <= 0)
            continue;
        e += led.intensity * intPow(cosBeam, led.exponent) * cosSurface / r2;
    }
    return e;
}

} // namespace vl::sim
