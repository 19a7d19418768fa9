// simulated_capture.h - a capture written by `veinlight simulate`, opened with its calibration
// and its ground truth: what every scoring tool and test of tests/stereo starts from.
#pragma once

#include <filesystem>

#include "hal/io/capture_dir.h"
#include "hal/sim/ground_truth.h"
#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"

namespace vl::stereo_test {

struct SimulatedCapture {
    io::Capture capture;
    geometry::Rig rig; // from the capture's calib.yaml (what the device would be given)
    sim::GroundTruth gt;
};

// Errors name the file that is missing or wrong.
Expected<SimulatedCapture> openSimulatedCapture(const std::filesystem::path& dir);

} // namespace vl::stereo_test
