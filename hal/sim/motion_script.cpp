// motion_script.cpp
#include "hal/sim/motion_script.h"

#include <cmath>
#include <numbers>

#include "hal/sim/sim_random.h"

namespace vl::sim {

namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kDeg = std::numbers::pi / 180.0;
double ease(double x) {
    return x * x * x * (x * (6 * x - 15) + 10);
}
} // namespace

Expected<MotionScript> MotionScript::make(const MotionOptions& o) {
    MotionScript m;
    m.options_ = o;
    if (o.script == "still")
        m.kind_ = Kind::Still;
    else if (o.script == "tremor")
        m.kind_ = Kind::Tremor;
    else if (o.script == "moving")
        m.kind_ = Kind::Moving;
    else if (o.script == "demo")
        m.kind_ = Kind::Demo;
    else
        return Error::badInput("motion script '" + o.script +
                               "' is not one of still, tremor, moving, demo");
    if (!(o.amplitudeMm >= 0) || o.amplitudeMm > 50)
        return Error::badInput("motion amplitude " + std::to_string(o.amplitudeMm) +
                               " mm is out of range 0 .. 50");
    if (m.kind_ == Kind::Demo && (!(o.stillS > 0) || !(o.movingS > 0)))
        return Error::badInput("demo motion needs positive still and moving durations");
    return m;
}

geometry::RigidTransform MotionScript::toTransform(const Displacement& d) {
    // Rodrigues by hand: cv::Rodrigues allocates, and this runs for every live frame.
    const cv::Vec3d w(d.roll, 0, d.yaw); // roll about u, yaw about the hand's z
    const double angle = cv::norm(w);
    cv::Matx33d R = cv::Matx33d::eye();
    if (angle > 1e-15) {
        const cv::Vec3d k = w / angle;
        const cv::Matx33d K(0, -k[2], k[1], k[2], 0, -k[0], -k[1], k[0], 0);
        R += std::sin(angle) * K + (1 - std::cos(angle)) * (K * K);
    }
    // Rotate about the middle of the dorsum (the hand frame's origin, on the table).
    return {R, {d.du, d.dv, d.dz}};
}

MotionScript::Displacement MotionScript::demoTarget(long cycle) const {
    if (cycle <= 0)
        return {};
    SimRandom rng(deriveSeed(options_.seed, 1000 + static_cast<uint64_t>(cycle)));
    const double a = options_.amplitudeMm;
    const double r = a * std::sqrt(rng.uniform(0.3, 1.0));
    const double phi = rng.uniform(0, kTwoPi);
    Displacement d;
    d.du = r * std::cos(phi);
    d.dv = r * std::sin(phi);
    d.dz = -0.15 * a * rng.uniform(); // lifting, never into the table
    d.yaw = rng.normal(0, 0.5 * kDeg) * a / 4.0;
    d.roll = rng.normal(0, 0.3 * kDeg) * a / 4.0;
    return d;
}

geometry::RigidTransform MotionScript::offset(double t) const {
    const double a = options_.amplitudeMm;
    switch (kind_) {
    case Kind::Still:
        return {};
    case Kind::Tremor: {
        // 8-11 Hz tremor of ~a/3 plus a 0.1-0.3 Hz drift of ~2a/3.
        Displacement d;
        d.du = a * (0.25 * std::sin(kTwoPi * 8.7 * t) + 0.1 * std::sin(kTwoPi * 10.9 * t + 1) +
                    0.65 * std::sin(kTwoPi * 0.17 * t));
        d.dv = a * (0.2 * std::sin(kTwoPi * 9.3 * t + 2) + 0.1 * std::sin(kTwoPi * 11.3 * t) +
                    0.7 * std::sin(kTwoPi * 0.23 * t + 0.5));
        d.dz = -a * 0.3 * (1 + std::sin(kTwoPi * 0.13 * t)) * 0.5;
        return toTransform(d);
    }
    case Kind::Moving: {
        Displacement d;
        d.du = a * 0.8 * std::sin(kTwoPi * 0.37 * t) + a * 0.2 * std::sin(kTwoPi * 1.1 * t + 1);
        d.dv = a * 0.6 * std::sin(kTwoPi * 0.29 * t + 2);
        d.dz = -a * 0.1 * (1 + std::sin(kTwoPi * 0.5 * t));
        d.yaw = 0.5 * kDeg * a / 4.0 * std::sin(kTwoPi * 0.23 * t);
        d.roll = 0.3 * kDeg * a / 4.0 * std::sin(kTwoPi * 0.31 * t + 1);
        return toTransform(d);
    }
    case Kind::Demo: {
        const DemoPhase p = demoPhase(t);
        const Displacement from = demoTarget(p.cycle);
        if (p.still)
            return toTransform(from);
        const Displacement to = demoTarget(p.cycle + 1);
        const double s = ease((p.local - options_.stillS) / options_.movingS);
        Displacement d;
        d.du = from.du + s * (to.du - from.du);
        d.dv = from.dv + s * (to.dv - from.dv);
        d.dz = from.dz + s * (to.dz - from.dz);
        d.yaw = from.yaw + s * (to.yaw - from.yaw);
        d.roll = from.roll + s * (to.roll - from.roll);
        return toTransform(d);
    }
    }
    return {};
}

MotionScript::DemoPhase MotionScript::demoPhase(double t) const {
    if (!(t > 0))
        return {}; // before the script starts: resting at rest 0
    const double period = options_.stillS + options_.movingS;
    const double cycles = std::floor(t / period);
    const double local = t - cycles * period;
    return {static_cast<long>(cycles), local, local < options_.stillS};
}

long MotionScript::demoCycle(double t) const {
    return kind_ == Kind::Demo ? demoPhase(t).cycle : 0;
}

long MotionScript::restAt(double t) const {
    if (kind_ != Kind::Demo)
        return -1;
    const DemoPhase p = demoPhase(t);
    return p.still ? p.cycle : -1;
}

geometry::RigidTransform MotionScript::restOffset(long cycle) const {
    return kind_ == Kind::Demo ? toTransform(demoTarget(cycle)) : geometry::RigidTransform{};
}

bool MotionScript::isMoving(double t) const {
    switch (kind_) {
    case Kind::Still:
    case Kind::Tremor:
        return false;
    case Kind::Moving:
        return options_.amplitudeMm > 0;
    case Kind::Demo:
        return !demoPhase(t).still && options_.amplitudeMm > 0;
    }
    return false;
}

} // namespace vl::sim
