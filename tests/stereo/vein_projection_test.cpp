// vein_projection_test.cpp - render::VeinProjector on exact geometry: a straight vein in front
// of a distortion-free projector, measured, without a depth, and seen but not measured.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "pipeline/render/depth_colours.h"
#include "pipeline/render/vein_projection.h"

namespace vl::render {
namespace {

// A projector looking down the left camera's axis from 60 mm beside it.
geometry::Rig projectorRig() {
    geometry::Rig rig;
    rig.left.K = cv::Matx33d(1500, 0, 640, 0, 1500, 512, 0, 0, 1);
    rig.left.size = {1280, 1024};
    rig.right = rig.left;
    rig.leftToRight.t = {-100, 0, 0};
    geometry::CameraModel p;
    p.K = cv::Matx33d(1900, 0, 640, 0, 1900, 360, 0, 0, 1);
    p.size = {1280, 720};
    rig.projector = p;
    rig.leftToProjector = geometry::RigidTransform{cv::Matx33d::eye(), {-60, 0, 0}};
    return rig;
}

// A vein along x at 350 mm, 1 mm radius, `depth` below the skin (NaN: unknown).
stereo::VeinSet straightVein(float depth) {
    stereo::VeinSet set;
    set.hasDepth = depth == depth;
    for (int k = 0; k <= 40; ++k) {
        stereo::VeinSample s;
        s.position = {-20.f + static_cast<float>(k), 0.f, 350.f};
        s.tangent = {1.f, 0.f, 0.f};
        s.radiusMm = 1.f;
        s.depthMm = depth;
        set.samples.push_back(s);
    }
    stereo::VeinCurve v;
    v.count = static_cast<uint32_t>(set.samples.size());
    v.lengthMm = 40.f;
    set.veins.push_back(v);
    return set;
}

// Lit pixels down the projector's column through the vein's middle, and their colour there.
int bandWidth(const cv::Mat& frame, cv::Vec3b* centre = nullptr) {
    const int x =
        frame.cols / 2 - 60 * 1900 / 350; // the vein's middle (x = 0 mm in the left frame)
    int lit = 0;
    for (int y = 0; y < frame.rows; ++y)
        lit += frame.at<cv::Vec3b>(y, x) != cv::Vec3b(0, 0, 0) ? 1 : 0;
    if (centre)
        *centre = frame.at<cv::Vec3b>(frame.rows / 2, x);
    return lit;
}

TEST(VeinProjector, DrawsAMeasuredVeinInItsDepthColourAsWideAsItIs) {
    auto projector = VeinProjector::create(projectorRig());
    ASSERT_TRUE(projector.ok());
    cv::Mat frame;
    const ProjectionStats st = projector->draw(straightVein(2.5f), frame);
    EXPECT_EQ(st.veins, 1);
    cv::Vec3b centre;
    const int width = bandWidth(frame, &centre);
    // 2 mm at 350 mm through a 1900 px lens: 10.9 px, plus the anti-aliased edge pixels.
    EXPECT_NEAR(width, 2.0 * 1900 / 350, 2.0);
    EXPECT_EQ(centre, depthColour(2.5f)) << "green: a typical superficial vein";
}

TEST(VeinProjector, DrawsAVeinSeenButNotMeasuredInWhiteAndNarrower) {
    auto projector = VeinProjector::create(projectorRig());
    ASSERT_TRUE(projector.ok());
    cv::Mat measuredFrame, unmeasuredFrame, bothFrame;
    projector->draw(straightVein(2.5f), measuredFrame);
    const int measured = bandWidth(measuredFrame);
    const stereo::VeinSet none;
    const stereo::VeinSet unmeasured = straightVein(std::nanf(""));
    const ProjectionStats st = projector->draw(none, unmeasuredFrame, &unmeasured);
    EXPECT_EQ(st.veins, 1);
    cv::Vec3b centre;
    const int narrower = bandWidth(unmeasuredFrame, &centre);
    EXPECT_EQ(centre, kUnknownDepthColour);
    const double scale = VeinProjectionParams{}.unmeasuredWidthScale;
    EXPECT_NEAR(narrower, measured * scale, 2.0);
    EXPECT_LT(narrower, measured);
    // Both sets in one frame, one coverage: the narrower band adds nothing beside the wider.
    const stereo::VeinSet vein = straightVein(2.5f);
    projector->draw(vein, bothFrame, &unmeasured);
    EXPECT_EQ(bandWidth(bothFrame), measured);
}

} // namespace
} // namespace vl::render
