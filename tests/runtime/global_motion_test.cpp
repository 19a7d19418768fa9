// GlobalMotionEstimator: the hand's global shift between two frames (the scheduler's stillness,
// the scan's check frames, SkinFit's drift), its size and its direction.
#include <cmath>

#include <gtest/gtest.h>

#include "pipeline/tracking/global_motion.h"

namespace vl::tracking {
namespace {

const cv::Size kSize(640, 512);

// A lit, textured hand whose content sits `dx`, `dy` px right of and below where it is at 0, 0,
// turned by `turnDeg` about the view's centre.
cv::Mat hand(double dx, double dy, double turnDeg = 0.0) {
    cv::Mat m(kSize, CV_8UC1, cv::Scalar(10));
    const double c = std::cos(turnDeg * CV_PI / 180), s = std::sin(turnDeg * CV_PI / 180);
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < kSize.width; ++x) {
            const double px = x - dx - 320, py = y - dy - 256;
            const double u = c * px + s * py + 320, v = -s * px + c * py + 256;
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

// A brisk move (a 12 mm move over 1.5 s at 30 fps, measured against the frame before a scan that
// took a second or two) is tens of pixels: one level from zero fell short of it by half or more.
TEST(GlobalMotion, AShiftOfTensOfPixelsIsMeasuredAndConverges) {
    GlobalMotionEstimator estimator(kSize);
    for (const cv::Point2d shift :
         {cv::Point2d(40, 0), cv::Point2d(0, -48), cv::Point2d(56, 28), cv::Point2d(-64, 24)}) {
        estimator.setReference(hand(0, 0));
        const GlobalMotion m = estimator.compareToReference(hand(shift.x, shift.y));
        ASSERT_TRUE(m.valid) << shift;
        EXPECT_TRUE(m.converged) << shift;
        EXPECT_NEAR(m.shiftPx.x, shift.x, 1.5) << shift;
        EXPECT_NEAR(m.shiftPx.y, shift.y, 1.5) << shift;
    }
}

// A translation explains a moved hand, not a turned one: what the shift leaves over says so.
TEST(GlobalMotion, AHandThatTurnedIsNotExplainedByItsShift) {
    GlobalMotionEstimator estimator(kSize);
    estimator.setReference(hand(0, 0));
    const GlobalMotion moved = estimator.compareToReference(hand(10, 4));
    ASSERT_TRUE(moved.valid);
    EXPECT_LT(moved.residual, 0.3);
    EXPECT_TRUE(moved.explains(0.5));
    const GlobalMotion turned = estimator.compareToReference(hand(10, 4, 10.0));
    ASSERT_TRUE(turned.valid);
    EXPECT_GT(turned.residual, 0.8);
    EXPECT_FALSE(turned.explains(0.5));
}

TEST(GlobalMotion, OneLevelFromZeroSaysWhenItHasNotConverged) {
    GlobalMotionParams oneLevel;
    oneLevel.coarseLevel = false;
    oneLevel.iterations = 2;
    GlobalMotionEstimator estimator(kSize, oneLevel);
    estimator.setReference(hand(0, 0));
    const GlobalMotion m = estimator.compareToReference(hand(40, 0));
    ASSERT_TRUE(m.valid);
    EXPECT_FALSE(m.converged);
    EXPECT_LT(m.shiftPx.x, 38.0); // short of the move
}

TEST(GlobalMotion, AStillHandDoesNotMoveAndNoHandIsNoMeasurement) {
    GlobalMotionEstimator estimator(kSize);
    estimator.setReference(hand(0, 0));
    const GlobalMotion still = estimator.compareToReference(hand(0, 0));
    ASSERT_TRUE(still.valid);
    EXPECT_TRUE(still.converged);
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
