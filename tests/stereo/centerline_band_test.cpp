// centerline_band_test.cpp - the 2D overlay's band along the left view's centrelines.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "pipeline/render/centerline_band.h"

namespace vl::render {
namespace {

// One straight branch along y = 50.3 from x = 20 to x = 180, every 2 px, `width` px wide.
segmentation::CenterlineGraph straightBranch(float width, bool faint = false) {
    segmentation::CenterlineGraph g;
    g.imageSize = {200, 100};
    for (int x = 20; x <= 180; x += 2) {
        segmentation::CenterlinePoint p;
        p.position = {static_cast<float>(x), 50.3f};
        p.tangent = {1.f, 0.f};
        p.width = width;
        g.points.push_back(p);
    }
    segmentation::CenterlineBranch b;
    b.pointCount = static_cast<uint32_t>(g.points.size());
    b.length = 160.f;
    b.meanWidth = width;
    b.faint = faint;
    g.branches.push_back(b);
    return g;
}

TEST(CenterlineBand, ABandOfTheScaledWidthAlongTheCentreline) {
    CenterlineBandParams params;
    params.widthScale = 0.6; // a 10 px vein: a band 6 px wide, |y - 50.3| <= 3
    cv::Mat1b band;
    drawCenterlineBand(straightBranch(10.f), params, band);
    ASSERT_EQ(band.size(), cv::Size(200, 100));
    for (int y = 40; y <= 60; ++y) {
        const bool inside = std::abs(static_cast<float>(y) - 50.3f) <= 3.f;
        EXPECT_EQ(band(y, 100), inside ? 255 : 0) << "y " << y;
    }
    // The ends are round: 3 px past the last points, no further.
    EXPECT_EQ(band(50, 182), 255);
    EXPECT_EQ(band(50, 184), 0);
    EXPECT_EQ(band(50, 16), 0);
    // A thin vein is drawn at the minimum width, visible on the skin.
    drawCenterlineBand(straightBranch(1.f), params, band);
    EXPECT_EQ(band(50, 100), 255);
    EXPECT_EQ(band(51, 100), 255);
    EXPECT_EQ(band(48, 100), 0);
}

TEST(CenterlineBand, ABranchRunningOffTheImageIsClippedToIt) {
    // A centreline fitted past the image's edges (a spline end, a vein leaving the frame) draws
    // what lies inside and touches nothing outside.
    segmentation::CenterlineGraph g = straightBranch(12.f);
    for (size_t i = 0; i < g.points.size(); ++i)
        g.points[i].position = {-60.f + 4.f * static_cast<float>(i),
                                -8.f + 1.5f * static_cast<float>(i)};
    g.points.back().position = {1e12f, -1e12f}; // far off, as a bad fit might leave it
    g.points[g.points.size() - 2].position = {std::numeric_limits<float>::quiet_NaN(), 0.f};
    cv::Mat1b band;
    drawCenterlineBand(g, {}, band);
    ASSERT_EQ(band.size(), cv::Size(200, 100));
    EXPECT_GT(cv::countNonZero(band), 500);
    EXPECT_EQ(band(0, 0), 0);
}

TEST(CenterlineBand, FaintBranchesAreLeftOutAndTheImageIsReused) {
    CenterlineBandParams params;
    cv::Mat1b band;
    drawCenterlineBand(straightBranch(10.f), params, band);
    const uint8_t* data = band.data;
    EXPECT_GT(cv::countNonZero(band), 500);
    // A faint branch (one view cannot call it a vein) draws nothing; the last frame's band is
    // cleared, in the same buffer.
    drawCenterlineBand(straightBranch(10.f, /*faint=*/true), params, band);
    EXPECT_EQ(cv::countNonZero(band), 0);
    EXPECT_EQ(band.data, data);
}

} // namespace
} // namespace vl::render
