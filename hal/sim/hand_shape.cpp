// hand_shape.cpp - the parts of the hand and how they are joined.
#include "hal/sim/hand_shape.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vl::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kFloor = -15.0; // mm below the table

// Cross-section profile: 0 at the outline, 1 from `x = 1` (one rolloff width inside) on, a
// quarter-parabola in between and a straight continuation below the table outside.
double profile(double x) {
    if (x >= 1)
        return 1;
    if (x >= 0)
        return 1 - (1 - x) * (1 - x);
    return 2 * x;
}

double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

// Distance from p to segment ab, and the segment parameter of the closest point.
double segmentDistance(cv::Vec2d p, cv::Vec2d a, cv::Vec2d b, double& s) {
    const cv::Vec2d ab = b - a;
    const double len2 = ab.dot(ab);
    s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return cv::norm(p - (a + s * ab));
}

cv::Vec2d dir(double angle) {
    return {std::cos(angle), std::sin(angle)};
}

} // namespace

HandShape HandShape::random(SimRandom& rng) {
    HandShape h;
    h.side_ = rng.sign();
    h.halfLength_ = rng.uniform(42, 48);
    h.halfWidth_ = rng.uniform(37, 44);
    h.taper_ = rng.uniform(0.15, 0.25);
    h.rolloff_ = rng.uniform(22, 30);
    h.top_ = rng.uniform(24, 32);
    h.crossDrop_ = rng.uniform(4, 9);
    h.lengthDrop_ = rng.uniform(2, 6);
    h.peakU_ = h.centreU_ - h.halfLength_ * rng.uniform(0.1, 0.5);
    h.knuckleU_ = h.centreU_ + h.halfLength_ - rng.uniform(4, 7);

    const double wristHalfWidth = h.halfWidth_ * (1 - h.taper_);
    const double forearmAngle = rng.uniform(-5, 5) * kDeg;
    h.forearm_.a = {h.centreU_ - h.halfLength_ + 15, 0};
    h.forearm_.b = h.forearm_.a - 260 * dir(forearmAngle);
    h.forearm_.radius = wristHalfWidth * rng.uniform(0.95, 1.1);
    // The forearm is about as high as the dorsum at the wrist and thickens away from it.
    h.forearm_.height = h.top_ + rng.uniform(-3, 2);
    h.forearm_.heightDrop = -rng.uniform(0, 8);

    // Fingers from the little finger (-v side of a right hand) to the index finger.
    const double spreadV[4] = {-0.75, -0.25, 0.25, 0.75};
    const double lengths[4] = {55, 68, 75, 70};
    const double radii[4] = {7.5, 8.5, 9.0, 8.5};
    const double heights[4] = {13, 15, 16, 15};
    const double fan = rng.uniform(2, 5) * kDeg;
    for (int i = 0; i < 4; ++i) {
        HandCapsule f;
        const double v = h.side_ * (spreadV[i] * h.halfWidth_ * 0.95 + rng.normal(0, 1.5));
        f.a = {h.knuckleU_ - 2, v};
        const double angle = h.side_ * (spreadV[i] * 2 * fan + rng.normal(0, 1.5 * kDeg));
        f.b = f.a + lengths[i] * rng.uniform(0.9, 1.1) * dir(angle);
        f.radius = radii[i] * rng.uniform(0.92, 1.08);
        f.height = heights[i] + rng.uniform(-1, 1);
        f.heightDrop = rng.uniform(2, 4);
        h.fingers_.push_back(f);
        HandBump k;
        k.centre = {h.knuckleU_, v};
        k.amplitude = rng.uniform(2.0, 4.0) * (i == 2 ? 1.15 : 1.0);
        k.sigmaU = rng.uniform(4.5, 6.0);
        k.sigmaV = rng.uniform(5.0, 7.0);
        h.knuckles_.push_back(k);
        HandRidge t;
        t.a = {h.centreU_ - h.halfLength_ + rng.uniform(5, 15), v * 0.3};
        t.b = {h.knuckleU_ - 3, v};
        t.amplitude = rng.uniform(0.4, 1.0);
        t.sigma = rng.uniform(1.4, 2.2);
        h.tendons_.push_back(t);
    }
    h.thumb_.a = {h.centreU_ - h.halfLength_ * rng.uniform(0.0, 0.35),
                  h.side_ * h.halfWidth_ * 0.85};
    // One draw per statement: the order of operands within an expression is unspecified.
    const double thumbLength = rng.uniform(55, 70);
    const double thumbAngle = h.side_ * rng.uniform(35, 60) * kDeg;
    h.thumb_.b = h.thumb_.a + thumbLength * dir(thumbAngle);
    h.thumb_.radius = rng.uniform(10, 12);
    h.thumb_.height = rng.uniform(17, 21);
    h.thumb_.heightDrop = 4;
    h.rippleAmplitude_ = rng.uniform(0.3, 0.8);
    h.rippleScale_ = rng.uniform(18, 35);
    h.ripple_ = GradientNoise(rng.next());
    return h;
}

double HandShape::dorsumInside(double u, double v) const {
    // Taper: the dorsum is narrower at the wrist; scale v so that the outline is a plain
    // superellipse. Its p-norm (p = 4) gives a rounded-rectangle outline whose inside "distance"
    // is smooth (a true distance to a box has creases along its medial axis, which would show as
    // shading lines).
    const double along = std::clamp((u - centreU_) / halfLength_, -1.0, 1.0);
    const double widthScale = 1 - taper_ * 0.5 * (1 - along);
    const double x = (u - centreU_) / halfLength_, y = v / (halfWidth_ * widthScale);
    const double x2 = x * x, y2 = y * y;
    const double norm = std::sqrt(std::sqrt(x2 * x2 + y2 * y2));
    return (1 - norm) * halfWidth_;
}

double HandShape::dorsumHeight(double u, double v) const {
    const double top = top_ - crossDrop_ * (v / halfWidth_) * (v / halfWidth_) -
                       lengthDrop_ * ((u - peakU_) / halfLength_) * ((u - peakU_) / halfLength_);
    // Far from the dorsum the dome formula goes negative; keep it positive so that the profile
    // (negative outside the outline) stays below the table there.
    return std::max(top, 5.0) * profile(dorsumInside(u, v) / rolloff_);
}

double HandShape::capsuleHeight(const HandCapsule& c, double u, double v) {
    double s = 0;
    const double d = segmentDistance({u, v}, c.a, c.b, s);
    return std::max(c.height - c.heightDrop * s, 1.0) * profile((c.radius - d) / c.radius);
}

double HandShape::baseHeight(double u, double v) const {
    double parts[7];
    int n = 0;
    parts[n++] = dorsumHeight(u, v);
    parts[n++] = capsuleHeight(forearm_, u, v);
    parts[n++] = capsuleHeight(thumb_, u, v);
    for (const HandCapsule& f : fingers_)
        parts[n++] = capsuleHeight(f, u, v);
    const double m = *std::max_element(parts, parts + n);
    double sum = 0;
    for (int i = 0; i < n; ++i)
        sum += std::exp((parts[i] - m) / blend_);
    return m + blend_ * std::log(sum);
}

double HandShape::height(double u, double v) const {
    // Far below the table the shape does not matter; a floor keeps the height field's slab
    // (and so every ray's march) short.
    const double base = std::max(baseHeight(u, v), kFloor);
    if (base <= 0)
        return base;
    const double onHand = smoothstep(0, 4, base);
    double extra = rippleAmplitude_ * ripple_.at(u / rippleScale_, v / rippleScale_);
    for (const HandBump& k : knuckles_) {
        const double du = (u - k.centre[0]) / k.sigmaU, dv = (v - k.centre[1]) / k.sigmaV;
        extra += k.amplitude * std::exp(-0.5 * (du * du + dv * dv));
    }
    for (const HandRidge& t : tendons_) {
        double s = 0;
        const double d = segmentDistance({u, v}, t.a, t.b, s);
        const double fade = smoothstep(0, 0.15, s) * smoothstep(1.0, 0.85, s);
        extra += t.amplitude * fade * std::exp(-0.5 * d * d / (t.sigma * t.sigma));
    }
    return base + onHand * extra;
}

void HandShape::flattenTendons() {
    for (HandRidge& t : tendons_)
        t.amplitude = 0;
}

bool HandShape::veinAllowed(double u, double v) const {
    if (u > knuckleU_ - 9)
        return false;
    if (dorsumInside(u, v) >= 0.55 * rolloff_)
        return true;
    double s = 0;
    const double d = segmentDistance({u, v}, forearm_.a, forearm_.b, s);
    return d <= forearm_.radius * 0.5 && u >= centreU_ - halfLength_ - 80;
}

cv::Rect2d HandShape::extent() const {
    double u0 = centreU_ - halfLength_, u1 = centreU_ + halfLength_;
    double v0 = -halfWidth_, v1 = halfWidth_;
    auto add = [&](const HandCapsule& c) {
        for (const cv::Vec2d& p : {c.a, c.b}) {
            u0 = std::min(u0, p[0] - c.radius);
            u1 = std::max(u1, p[0] + c.radius);
            v0 = std::min(v0, p[1] - c.radius);
            v1 = std::max(v1, p[1] + c.radius);
        }
    };
    add(forearm_);
    add(thumb_);
    for (const HandCapsule& f : fingers_)
        add(f);
    return {u0, v0, u1 - u0, v1 - v0};
}

} // namespace vl::sim
