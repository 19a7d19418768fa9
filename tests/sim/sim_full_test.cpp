// Full-size (1280x1024) hand captures: the figures quoted in docs/simulator.md, measured at the
// real resolution over a few seeds. Label `slow`.
#include <cstdio>

#include <gtest/gtest.h>

#include "tests/sim/sim_checks.h"
#include "tests/support/test_support.h"

namespace vl::sim {
namespace {

class FullSizeHand : public ::testing::TestWithParam<int> {};

TEST_P(FullSizeHand, MeetsTheSimulatorsPromises) {
    CaptureSpec spec;
    spec.seed = static_cast<uint64_t>(GetParam());
    const auto dir = vl::test::scratchDir("sim_full_" + std::to_string(GetParam())) / "capture";
    const Status s = renderCapture(spec, dir);
    ASSERT_TRUE(s.ok()) << s.error().message;
    const auto t = test::triangulateTrueCentrelines(dir);
    const auto d = test::decodeAgainstTruth(dir, 3);
    const auto r = test::ridgeFilterDice(dir);
    std::printf("seed %d: triangulation %d points max %.1e mm | gray %d px, %.2f %% within one "
                "stripe, %.2f %% exact | ridge Dice %.3f (sigma %.0f px)\n",
                GetParam(), t.points, t.maxErrorMm, d.litHandPixels, 100 * d.withinOneStripe,
                100 * d.exactStripe, r.bestDice, r.bestSigma);
    EXPECT_GT(t.points, 200);
    EXPECT_LT(t.maxErrorMm, 0.01);
    EXPECT_GT(d.withinOneStripe, 0.95);
    EXPECT_GT(r.bestDice, 0.1);
    EXPECT_LT(r.bestDice, 0.7);
}

INSTANTIATE_TEST_SUITE_P(Seeds, FullSizeHand, ::testing::Values(1, 2, 3));

} // namespace
} // namespace vl::sim
