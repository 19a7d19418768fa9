// motion_script.h - how the simulated hand moves over time.
//
// The motion is a small rigid displacement of the hand in its own frame (the table stays put):
//   still   - never moves;
//   tremor  - a physiological tremor and slow drift, sub-millimetre (amplitude = its peak), while
//             the hand counts as still;
//   moving  - a continuous smooth wander of up to `amplitudeMm`;
//   demo    - still for stillS, then a smooth move (quintic ease, movingS long) to a new rest
//             position within `amplitudeMm` of the start, then still again, and so on.
#pragma once

#include <cstdint>
#include <string>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"

namespace vl::sim {

struct MotionOptions {
    std::string script = "still"; // still | tremor | moving | demo
    double amplitudeMm = 4.0;
    double stillS = 3.0;
    double movingS = 1.5;
    uint64_t seed = 1;
};

class MotionScript {
public:
    MotionScript() = default;
    // Checks the options: an unknown script or a negative duration is bad input.
    static Expected<MotionScript> make(const MotionOptions& options);

    // Displacement of the hand at time t (s): hand-frame point at rest -> where it is now.
    [[nodiscard]] geometry::RigidTransform offset(double tSeconds) const;
    [[nodiscard]] bool isMoving(double tSeconds) const;

    // The demo script's rests: cycle c is the still phase at rest c (rest 0 = no displacement)
    // followed by the move to rest c + 1. Only the demo script has rests.
    [[nodiscard]] bool hasRests() const { return kind_ == Kind::Demo; }
    // The cycle time t lies in (0 before the script starts and for the other scripts).
    [[nodiscard]] long demoCycle(double tSeconds) const;
    // The rest whose still phase t lies in, -1 while the hand moves (or without rests).
    [[nodiscard]] long restAt(double tSeconds) const;
    // Where rest `cycle` has the hand: offset() anywhere in that rest's still phase.
    [[nodiscard]] geometry::RigidTransform restOffset(long cycle) const;
    [[nodiscard]] const MotionOptions& options() const { return options_; }

private:
    enum class Kind { Still, Tremor, Moving, Demo };
    struct Displacement {
        double du = 0, dv = 0, dz = 0; // mm
        double yaw = 0, roll = 0;      // rad
    };
    // Where t lies in the demo script: its cycle, the time into it, and whether that is the
    // still phase. The one place the cycle arithmetic lives (offset(), isMoving(), restAt()).
    struct DemoPhase {
        long cycle = 0;
        double local = 0;
        bool still = true;
    };
    [[nodiscard]] DemoPhase demoPhase(double tSeconds) const;
    [[nodiscard]] Displacement demoTarget(long cycle) const;
    static geometry::RigidTransform toTransform(const Displacement& d);

    MotionOptions options_;
    Kind kind_ = Kind::Still;
};

} // namespace vl::sim
