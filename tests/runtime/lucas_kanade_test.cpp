// The tracker's own image pyramid and pyramidal Lucas-Kanade (pipeline/tracking): exact box
// levels and gradients, sub-pixel shifts recovered, and the windows it must refuse. In
// runtime_test, so that CI also runs it under ASan+UBSan and TSan: both index pixels by hand.
#include <cmath>

#include <gtest/gtest.h>

#include "pipeline/tracking/image_pyramid.h"
#include "pipeline/tracking/lucas_kanade.h"

namespace vl::tracking {
namespace {

const cv::Size kSize(320, 256);

// A smooth texture of vein-sized blobs whose content sits dx, dy px right of and below where
// it is at 0, 0 (8-bit, as the cameras give it).
cv::Mat texture(double dx, double dy) {
    cv::Mat m(kSize, CV_8UC1);
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < kSize.width; ++x) {
            const double u = x - dx, v = y - dy;
            m.at<uint8_t>(y, x) = static_cast<uint8_t>(
                std::lround(128 + 60 * std::sin(u * 0.11) * std::cos(v * 0.09) +
                            30 * std::sin((u - v) * 0.05)));
        }
    return m;
}

TEST(ImagePyramid, LevelsAreBoxAveragesWithCentralDifferenceGradients) {
    cv::Mat frame(9, 12, CV_8UC1);
    cv::randu(frame, 0, 255);
    ImagePyramid p;
    p.build(frame, 2);
    ASSERT_EQ(p.levels(), 2);
    const cv::Mat1f& l0 = p.image(0);
    ASSERT_EQ(l0.size(), cv::Size(6, 4)); // the odd last row is left out
    for (int y = 0; y < l0.rows; ++y)
        for (int x = 0; x < l0.cols; ++x) {
            const float box = 0.25f * static_cast<float>(frame.at<uint8_t>(2 * y, 2 * x) +
                                                         frame.at<uint8_t>(2 * y, 2 * x + 1) +
                                                         frame.at<uint8_t>(2 * y + 1, 2 * x) +
                                                         frame.at<uint8_t>(2 * y + 1, 2 * x + 1));
            EXPECT_FLOAT_EQ(l0(y, x), box) << x << "," << y;
            const int xl = std::max(0, x - 1), xr = std::min(l0.cols - 1, x + 1);
            const int yu = std::max(0, y - 1), yd = std::min(l0.rows - 1, y + 1);
            EXPECT_FLOAT_EQ(p.gradX(0)(y, x), 0.5f * (l0(y, xr) - l0(y, xl))) << x << "," << y;
            EXPECT_FLOAT_EQ(p.gradY(0)(y, x), 0.5f * (l0(yd, x) - l0(yu, x))) << x << "," << y;
        }
    EXPECT_EQ(p.image(1).size(), cv::Size(3, 2));
}

TEST(LucasKanade, RecoversASubPixelShiftOfATexturedFrame) {
    const cv::Point2f shift(3.4f, -2.7f);
    ImagePyramid a, b;
    a.build(texture(0, 0), 3);
    b.build(texture(shift.x, shift.y), 3);
    const LucasKanade lk;
    int tracked = 0;
    // Points whose window stays inside at every level (7 px of level 2 are 56 input px).
    for (int y = 70; y <= 186; y += 29)
        for (int x = 70; x <= 250; x += 45) {
            const cv::Point2f from(static_cast<float>(x), static_cast<float>(y));
            cv::Point2f to;
            float residual = -1;
            ASSERT_TRUE(lk.track(a, b, from, from, to, &residual)) << from;
            EXPECT_NEAR(to.x - from.x, shift.x, 0.05) << from;
            EXPECT_NEAR(to.y - from.y, shift.y, 0.05) << from;
            EXPECT_GE(residual, 0.f);
            EXPECT_LT(residual, 2.f) << from; // 8-bit levels
            ++tracked;
        }
    EXPECT_EQ(tracked, 25);
}

TEST(LucasKanade, FollowsAShiftBeyondItsReachFromAGuess) {
    const cv::Point2f shift(38.f, 21.f);
    ImagePyramid a, b;
    a.build(texture(0, 0), 3);
    b.build(texture(shift.x, shift.y), 3);
    const LucasKanade lk;
    const cv::Point2f from(120, 110);
    cv::Point2f to;
    ASSERT_TRUE(lk.track(a, b, from, from + shift + cv::Point2f(2.5f, -2.f), to));
    EXPECT_NEAR(to.x - from.x, shift.x, 0.05);
    EXPECT_NEAR(to.y - from.y, shift.y, 0.05);
}

TEST(LucasKanade, RefusesWindowsOffTheImageAndWithoutTexture) {
    ImagePyramid a, b;
    a.build(texture(0, 0), 3);
    b.build(texture(1, 1), 3);
    const LucasKanade lk;
    cv::Point2f to;
    // The window (7 px at every level; 8 input px a level-2 pixel) leaves the image.
    EXPECT_FALSE(lk.track(a, b, {10, 128}, {10, 128}, to));
    EXPECT_FALSE(lk.track(a, b, {160, 250}, {160, 250}, to));
    // ... or is led off it by the guess.
    EXPECT_FALSE(lk.track(a, b, {160, 128}, {1000, 128}, to));
    // A flat frame has no structure to follow.
    ImagePyramid flat;
    flat.build(cv::Mat(kSize, CV_8UC1, cv::Scalar(90)), 3);
    EXPECT_FALSE(lk.track(flat, flat, {160, 128}, {160, 128}, to));
}

} // namespace
} // namespace vl::tracking
