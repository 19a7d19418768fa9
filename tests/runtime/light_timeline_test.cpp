// The simulated rig's light: LED shares and projector frames over an exposure window.
#include <gtest/gtest.h>

#include "hal/sim/light_timeline.h"

namespace vl::sim {
namespace {

constexpr int64_t kMs = 1'000'000;

TEST(LightTimeline, LedFractionOfAnExposure) {
    LightTimeline t({64, 48});
    t.ledsChanged(0, true);
    t.ledsChanged(10 * kMs, false);
    Illumination il;
    std::array<cv::Mat, Illumination::kMaxProjectorFrames> scratch;
    t.illuminationFor(2 * kMs, 6 * kMs, il, scratch);
    EXPECT_DOUBLE_EQ(il.nirLedFraction, 1.0);
    t.illuminationFor(8 * kMs, 12 * kMs, il, scratch);
    EXPECT_DOUBLE_EQ(il.nirLedFraction, 0.5);
    t.illuminationFor(12 * kMs, 16 * kMs, il, scratch);
    EXPECT_DOUBLE_EQ(il.nirLedFraction, 0.0);
}

TEST(LightTimeline, ExposureInADarkRefreshSeesNoProjector) {
    LightTimeline t({64, 48});
    const cv::Mat overlay(48, 64, CV_8UC3, cv::Scalar(0, 255, 0));
    t.projectorFlipped(0, &overlay);          // overlay 0 .. 16.7 ms
    t.projectorFlipped(16'700'000, nullptr);  // dark 16.7 .. 33.3 ms
    t.projectorFlipped(33'300'000, &overlay); // overlay again
    Illumination il;
    std::array<cv::Mat, Illumination::kMaxProjectorFrames> scratch;
    t.illuminationFor(16'700'000, 16'700'000 + 8 * kMs, il, scratch);
    EXPECT_EQ(il.projectorCount, 0u) << "an 8 ms exposure in the dark refresh";
    t.illuminationFor(16'700'000 + 10 * kMs, 16'700'000 + 20 * kMs, il, scratch);
    ASSERT_EQ(il.projectorCount, 1u)
        << "a 10 ms exposure from 26.7 ms runs into the overlay at 33.3 ms";
    EXPECT_NEAR(il.projector[0].fraction, 0.34, 0.01);
    EXPECT_EQ(il.projector[0].image->at<cv::Vec3b>(0, 0), cv::Vec3b(0, 255, 0));
}

} // namespace
} // namespace vl::sim
