// simulated_capture.cpp - see simulated_capture.h.
#include "tests/stereo/simulated_capture.h"

namespace vl::stereo_test {

Expected<SimulatedCapture> openSimulatedCapture(const std::filesystem::path& dir) {
    auto capture = io::openCapture(dir);
    if (!capture)
        return capture.error();
    auto rig = capture->calib.rig("calib.yaml");
    if (!rig)
        return rig.error();
    auto gt = sim::GroundTruth::load(dir);
    if (!gt)
        return gt.error();
    return SimulatedCapture{std::move(*capture), std::move(*rig), std::move(*gt)};
}

} // namespace vl::stereo_test
