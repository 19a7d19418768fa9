// sim_rig.h - the simulated rig: one random hand scene per seed, rendered live for the
// daemon's simulated cameras.
//
// create() builds the scene and does the one-off precompute (surface maps per view); render()
// then produces one 8-bit camera image per call, fast enough for 1280x1024 stereo at >= 30 fps
// on one core, and without allocation in steady state.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "hal/io/capture_dir.h"
#include "hal/sim/illumination.h"
#include "pipeline/geometry/rig.h"

namespace vl::sim {

struct SimRigOptions {
    int seed = 1;
    std::string motion = "demo";    // still | demo (still, move, still, ...) | moving | tremor
    double motionAmplitudeMm = 4.0; // peak displacement of the hand while moving
    double stillS = 3.0;            // demo script: seconds still
    double movingS = 1.5;           // demo script: seconds moving
    // Demo script: compute the light maps of each next rest in a background thread, so that a
    // resting hand is rendered exactly (live_sim_rig.h). Off: every displaced pose is warped
    // from the start pose, and a render depends on nothing but its arguments.
    bool restRenders = true;
    cv::Size cameraSize{1280, 1024};
    cv::Size projectorSize{1280, 720};
};

class SimRig {
public:
    virtual ~SimRig() = default;

    // Builds the scene of options.seed (the same hand as `veinlight simulate --kind hand --seed N`)
    // and precomputes its views: about a second per view on one core. Returns nullptr if the
    // options are invalid (unknown motion script, sizes below 64x64); tryCreate() says why.
    static std::unique_ptr<SimRig> create(const SimRigOptions& options);
    static Expected<std::unique_ptr<SimRig>> tryCreate(const SimRigOptions& options);

    // The true calibration of the simulated rig (with the projector).
    [[nodiscard]] virtual const geometry::Rig& calibration() const = 0;
    [[nodiscard]] virtual cv::Size cameraSize() const = 0;

    // Renders what camera `view` records for an exposure that starts `tSeconds` after the start
    // of the motion script and lasts `exposureS`, at analogue gain `gain`, under `light`.
    // `out` is CV_8UC1 at cameraSize(), preallocated by the caller. Safe to call concurrently
    // for the two views.
    virtual void render(io::View view, double tSeconds, double exposureS, double gain,
                        const Illumination& light, cv::Mat& out) = 0;

    // Whether the motion script has the hand moving at `tSeconds` (for tests of the idle-window
    // scheduler; the daemon itself measures motion from the images).
    [[nodiscard]] virtual bool isMoving(double tSeconds) const = 0;
};

} // namespace vl::sim
