// Motion scripts: the demo's still and moving phases, smooth moves, a sub-millimetre tremor,
// an unknown script refused. Pure logic: no render, so it runs emulated too.
#include <algorithm>

#include <gtest/gtest.h>

#include "hal/sim/motion_script.h"

namespace vl::sim {
namespace {

TEST(SimMotion, ScriptsMoveAsDocumented) {
    MotionOptions o;
    o.script = "demo";
    o.amplitudeMm = 4;
    o.stillS = 3;
    o.movingS = 1.5;
    auto demo = MotionScript::make(o);
    ASSERT_TRUE(demo.ok());
    EXPECT_FALSE(demo->isMoving(1.0));
    EXPECT_TRUE(demo->isMoving(3.5));
    EXPECT_FALSE(demo->isMoving(5.0));
    EXPECT_EQ(cv::norm(demo->offset(1.0).t), 0.0);
    const double moved = cv::norm(demo->offset(5.0).t);
    EXPECT_GT(moved, 0.5);
    EXPECT_LT(moved, 4.0 + 1e-9);
    // Smooth: no jumps between 1 ms steps.
    for (double t = 2.9; t < 4.6; t += 0.001)
        EXPECT_LT(cv::norm(demo->offset(t + 0.001).t - demo->offset(t).t), 0.02);
    o.script = "tremor";
    o.amplitudeMm = 0.3;
    auto tremor = MotionScript::make(o);
    ASSERT_TRUE(tremor.ok());
    double peak = 0;
    for (double t = 0; t < 10; t += 0.01)
        peak = std::max(peak, cv::norm(tremor->offset(t).t));
    EXPECT_GT(peak, 0.05);
    EXPECT_LT(peak, 0.5); // sub-millimetre
    EXPECT_FALSE(tremor->isMoving(2.0));
    o.script = "wobble";
    EXPECT_FALSE(MotionScript::make(o).ok());
}

} // namespace
} // namespace vl::sim
