// The live render path allocates nothing once warmed up: every global operator new in this
// binary is counted.
#include <gtest/gtest.h>

#include "hal/sim/sim_rig.h"
#include "tests/support/allocation_counter.h"

namespace vl::sim {
namespace {

TEST(SimRigRender, AllocatesNothingInSteadyState) {
    SimRigOptions o;
    o.seed = 2;
    o.motion = "moving"; // the warp path too
    o.cameraSize = {320, 256};
    o.projectorSize = {640, 360};
    auto rig = SimRig::create(o);
    ASSERT_NE(rig, nullptr);
    cv::Mat left(o.cameraSize, CV_8UC1), right(o.cameraSize, CV_8UC1);
    cv::Mat overlay(o.projectorSize, CV_8UC3, cv::Scalar(0, 200, 0));
    Illumination light;
    light.nirLedFraction = 0.7;
    light.projectorCount = 2;
    light.projector[0] = {&overlay, 0.3};
    light.projector[1] = {nullptr, 0.7};
    for (int i = 0; i < 2; ++i) { // warm-up
        rig->render(io::View::Left, 0.1 * i, 0.008, 2.0, light, left);
        rig->render(io::View::Right, 0.1 * i, 0.008, 2.0, light, right);
    }
    const uint64_t before = test::allocationCount();
    for (int i = 0; i < 10; ++i) {
        rig->render(io::View::Left, 1 + 0.033 * i, 0.008, 2.0, light, left);
        rig->render(io::View::Right, 1 + 0.033 * i, 0.008, 2.0, light, right);
    }
    EXPECT_EQ(test::allocationCount() - before, 0u);
}

} // namespace
} // namespace vl::sim
