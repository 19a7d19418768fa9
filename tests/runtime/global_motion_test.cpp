// GlobalMotionEstimator: the hand's global shift between two frames (the scheduler's stillness,
// the scan's check frames, SkinFit's drift), its size and its direction.
#include <cmath>

#include <gtest/gtest.h>

#include "pipeline/tracking/global_motion.h"

namespace vl::tracking {
namespace {

const cv::Size kSize(640, 512);

// A lit, textured hand whose content sits `dx`, `dy` px right of and below where it is at 0, 0.
cv::Mat hand(double dx, double dy) {
    cv::Mat m(kSize, CV_8UC1, cv::Scalar(10));
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < kSize.width; ++x) {
            const double u = x - dx, v = y - dy;
            if (std::abs(u - 320) > 240 || std::abs(v - 256) > 180)
                continue; // the background around the hand
            m.at<uint8_t>(y, x) =
                static_cast<uint8_t>(140 + 50 * std::sin(u * 0.05) * std::cos(v * 0.04) +
                                     30 * std::sin((u + v) * 0.021));
        }
    return m;
}

TEST(GlobalMotion, AShiftIsMeasuredWithItsDirection) {
    GlobalMotionEstimator estimator(kSize);
    for (const cv::Point2d shift : {cv::Point2d(12, 0), cv::Point2d(0, -10), cv::Point2d(-9, 7)}) {
        estimator.setReference(hand(0, 0));
        const GlobalMotion m = estimator.compareToReference(hand(shift.x, shift.y));
        ASSERT_TRUE(m.valid);
        EXPECT_NEAR(m.shiftPx.x, shift.x, 1.5) << shift;
        EXPECT_NEAR(m.shiftPx.y, shift.y, 1.5) << shift;
        EXPECT_NEAR(m.magnitudePx, std::hypot(shift.x, shift.y), 1.5) << shift;
    }
}

TEST(GlobalMotion, AStillHandDoesNotMoveAndNoHandIsNoMeasurement) {
    GlobalMotionEstimator estimator(kSize);
    estimator.setReference(hand(0, 0));
    const GlobalMotion still = estimator.compareToReference(hand(0, 0));
    ASSERT_TRUE(still.valid);
    EXPECT_LT(still.magnitudePx, 0.2);
    EXPECT_GT(still.handFraction, 0.4);
    const cv::Mat empty(kSize, CV_8UC1, cv::Scalar(5));
    estimator.setReference(empty);
    const GlobalMotion dark = estimator.compareToReference(empty);
    EXPECT_FALSE(dark.valid);
    EXPECT_LT(dark.handFraction, 0.01);
}

} // namespace
} // namespace vl::tracking
