// The shading map of the scanned skin against a sphere's exact shading (n . l to the point
// halfway between the cameras), in both views; its continuation past the skin; bad input.
#include <cmath>

#include <gtest/gtest.h>

#include "pipeline/structured_light/skin_model.h"
#include "pipeline/structured_light/skin_shading.h"
#include "tests/structured_light/synthetic_scan.h"

namespace vl::structured_light {
namespace {

const cv::Vec3d kCentre(5, 0, 400); // a sphere as large as a hand's dorsum is curved
constexpr double kRadius = 60;

std::optional<cv::Vec3d> sphereHit(const cv::Vec3d& o, const cv::Vec3d& d) {
    static const test::Surface sphere = test::sphereSurface(kCentre, kRadius);
    const auto hit = sphere.intersect(o, d);
    return hit ? std::optional<cv::Vec3d>(o + hit->distance * d) : std::nullopt;
}

// The sphere as the left camera's scan sees it: one point per pixel.
std::vector<cv::Point3f> sphereScan(const geometry::CameraModel& left) {
    std::vector<cv::Point3f> points;
    for (int y = 0; y < left.size.height; ++y)
        for (int x = 0; x < left.size.width; ++x)
            if (const auto hit = sphereHit({0, 0, 0}, left.ray({double(x), double(y)})))
                points.emplace_back(static_cast<float>((*hit)[0]), static_cast<float>((*hit)[1]),
                                    static_cast<float>((*hit)[2]));
    return points;
}

// The exact cosine at the sphere point a view's pixel sees (nothing off the sphere).
std::optional<double> trueCosine(const geometry::Rig& rig, int view, cv::Point2d pixel) {
    const cv::Vec3d origin = view == 0 ? cv::Vec3d(0, 0, 0) : rig.leftToRight.centre();
    const cv::Vec3d ray =
        view == 0 ? rig.left.ray(pixel) : rig.leftToRight.R.t() * rig.right.ray(pixel);
    const auto hit = sphereHit(origin, ray);
    if (!hit)
        return std::nullopt;
    const cv::Vec3d n = (*hit - kCentre) / kRadius;
    const cv::Vec3d light = 0.5 * rig.leftToRight.centre();
    return n.dot(cv::normalize(light - *hit));
}

class SkinShadingTest : public ::testing::Test {
protected:
    void SetUp() override {
        rig_ = test::syntheticRig({640, 512}, 340.0);
        skin_ = SkinModel::build(sphereScan(rig_.left), rig_.left, SkinModelParams{});
        ASSERT_FALSE(skin_.empty());
    }
    geometry::Rig rig_;
    SkinModel skin_;
};

// Ratios between pixels, as the map is relative (median 1 over the skin): within 1 % of the
// sphere's own, from its centre out to where the skin turns 45 degrees away.
TEST_F(SkinShadingTest, FollowsTheSkinsCosineToTheLightInBothViews) {
    for (int view = 0; view < 2; ++view) {
        const auto map = skinShading(skin_, rig_, view);
        ASSERT_TRUE(map.ok()) << map.error().message;
        ASSERT_EQ(map->size(), (view == 0 ? rig_.left : rig_.right).size);
        const cv::Point2d ref(320, 256);
        const auto refCos = trueCosine(rig_, view, ref);
        ASSERT_TRUE(refCos.has_value());
        int checked = 0;
        for (int y = 16; y < 512; y += 30)
            for (int x = 20; x < 640; x += 30) {
                const auto c = trueCosine(rig_, view, {double(x), double(y)});
                if (!c || *c < 0.7)
                    continue;
                const double expected = *c / *refCos;
                const double got = (*map)(y, x) / (*map)(256, 320);
                EXPECT_NEAR(got, expected, 0.01 * expected)
                    << "view " << view << " at " << x << "," << y;
                ++checked;
            }
        EXPECT_GT(checked, 40) << "view " << view;
        // Some of the sphere turns well away from the light: the map is not flat.
        double lo = 0, hi = 0;
        cv::minMaxLoc(*map, &lo, &hi);
        EXPECT_LT(lo, 0.8);
    }
}

// Where the scan has a hole (a projector shadow on the hand), the map continues the skin
// around it smoothly: no edge for the filters to take for a line, and close to the skin's own
// shading there.
TEST_F(SkinShadingTest, ContinuesSmoothlyAcrossAHoleInTheScan) {
    const cv::Point2d hole(400, 300);
    std::vector<cv::Point3f> points;
    for (const cv::Point3f& p : sphereScan(rig_.left))
        if (cv::norm(rig_.left.project(cv::Vec3d(p.x, p.y, p.z)) - hole) > 30)
            points.push_back(p);
    const SkinModel holed = SkinModel::build(points, rig_.left, SkinModelParams{});
    ASSERT_FALSE(holed.atPixel(hole).has_value()); // the model's own filling leaves it open
    const auto map = skinShading(holed, rig_, 0);
    const auto whole = skinShading(skin_, rig_, 0);
    ASSERT_TRUE(map.ok() && whole.ok());
    // Both maps are relative to their own median: compare them relative to a pixel of skin.
    const float scale = (*whole)(256, 320) / (*map)(256, 320);
    float step = 0, off = 0;
    for (int y = 270; y <= 330; ++y)
        for (int x = 370; x <= 430; ++x) {
            step = std::max({step, std::abs((*map)(y, x) - (*map)(y, x - 1)),
                             std::abs((*map)(y, x) - (*map)(y - 1, x))});
            off = std::max(off, std::abs(scale * (*map)(y, x) - (*whole)(y, x)));
        }
    EXPECT_LT(step, 0.03f); // the sphere's own shading changes by up to 0.012 a pixel here
    EXPECT_LT(off, 0.15f);  // a fill, not the truth: the sphere turns 20 degrees across the hole
}

TEST_F(SkinShadingTest, RefusesAnEmptyModelAndAnUnknownView) {
    const auto empty = skinShading(SkinModel{}, rig_, 0);
    ASSERT_FALSE(empty.ok());
    EXPECT_EQ(empty.error().kind, ErrorKind::BadInput);
    EXPECT_NE(empty.error().message.find("empty"), std::string::npos);
    EXPECT_FALSE(skinShading(skin_, rig_, 2).ok());
    // A light given explicitly is used: moved far to the side, the map changes.
    SkinShadingParams side;
    side.lightMm = cv::Vec3d(300, 0, 0);
    const auto a = skinShading(skin_, rig_, 0), b = skinShading(skin_, rig_, 0, side);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_GT(cv::norm(*a, *b, cv::NORM_INF), 0.1);
}

// The ring's offset from the cameras' midpoint (segmentation.led_ring_offset_*_mm) moves the
// light by just that much: the same map as the light given there explicitly.
TEST_F(SkinShadingTest, TheRingsOffsetMovesTheLightFromTheCamerasMidpoint) {
    SkinShadingParams offset, placed;
    offset.lightOffsetMm = cv::Vec3d(120, -40, 10);
    placed.lightMm = 0.5 * rig_.leftToRight.centre() + offset.lightOffsetMm;
    const auto centred = skinShading(skin_, rig_, 1);
    const auto a = skinShading(skin_, rig_, 1, offset), b = skinShading(skin_, rig_, 1, placed);
    ASSERT_TRUE(centred.ok() && a.ok() && b.ok());
    EXPECT_EQ(cv::norm(*a, *b, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(*a, *centred, cv::NORM_INF), 0.02);
}

} // namespace
} // namespace vl::structured_light
