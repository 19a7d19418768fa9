// hand_shape.h - the analytic shape of the back of a hand lying on a table.
//
// Hand frame: origin on the table under the middle of the dorsum, u along the hand towards the
// fingers, v across it, z away from the cameras; height h(u, v) is measured up from the table.
// The dorsum is a tapered superellipse with a domed top; forearm, fingers and thumb are capsules
// with rounded cross-sections; they are joined by a smooth maximum so that the skin is smooth
// everywhere. Knuckle bumps, extensor-tendon ridges and a low ripple are added on top. Outside the
// hand the height function continues below the table, so the table plane hides it there.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "hal/sim/gradient_noise.h"
#include "hal/sim/sim_random.h"

namespace vl::sim {

struct HandCapsule {
    cv::Vec2d a, b;        // axis end points (u, v), mm
    double radius = 10;    // half-width in plan view
    double height = 15;    // top height at a
    double heightDrop = 0; // the top is this much lower at b
};

struct HandRidge {
    cv::Vec2d a, b;
    double amplitude = 0.5; // mm
    double sigma = 2.0;     // mm
};

struct HandBump {
    cv::Vec2d centre;
    double amplitude = 3;
    double sigmaU = 5, sigmaV = 6;
};

class HandShape {
public:
    static HandShape random(SimRandom& rng);

    // Height above the table (negative outside the hand).
    [[nodiscard]] double height(double u, double v) const;
    // Height of the hand's parts before the knuckles, tendons and ripple are added.
    [[nodiscard]] double baseHeight(double u, double v) const;
    // Distance inside the dorsum outline (negative outside).
    [[nodiscard]] double dorsumInside(double u, double v) const;
    // Where veins may run: the flat top of the dorsum and of the wrist, short of the knuckles.
    [[nodiscard]] bool veinAllowed(double u, double v) const;
    // Bounding box of the hand in (u, v), mm.
    [[nodiscard]] cv::Rect2d extent() const;

    [[nodiscard]] const std::vector<HandRidge>& tendons() const { return tendons_; }
    // The tendons keep their place and lose their relief (scene_ablation.h).
    void flattenTendons();
    [[nodiscard]] const std::vector<HandBump>& knuckles() const { return knuckles_; }
    [[nodiscard]] const std::vector<HandCapsule>& fingers() const { return fingers_; }
    [[nodiscard]] double knuckleU() const { return knuckleU_; }
    [[nodiscard]] double wristU() const { return centreU_ - halfLength_; }
    [[nodiscard]] double halfWidth() const { return halfWidth_; }
    [[nodiscard]] double side() const { return side_; }
    [[nodiscard]] double topHeight() const { return top_; }

private:
    [[nodiscard]] double dorsumHeight(double u, double v) const;
    static double capsuleHeight(const HandCapsule& c, double u, double v);

    double side_ = 1; // +1: thumb on +v (a right hand seen from above), -1: a left hand
    double centreU_ = 0, halfLength_ = 45, halfWidth_ = 40, taper_ = 0.2;
    double rolloff_ = 13, top_ = 28, crossDrop_ = 6, lengthDrop_ = 4, peakU_ = -10;
    double knuckleU_ = 40;
    double blend_ = 2.5; // smooth-maximum width, mm
    HandCapsule forearm_;
    HandCapsule thumb_;
    std::vector<HandCapsule> fingers_;
    std::vector<HandBump> knuckles_;
    std::vector<HandRidge> tendons_;
    double rippleAmplitude_ = 0.5, rippleScale_ = 25;
    GradientNoise ripple_;
};

} // namespace vl::sim
