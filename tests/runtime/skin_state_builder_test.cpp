// The SkinState a scan gives the worker: every part built from a skin model, the same with the
// shading on a helper thread as on one thread, and what is missing named, never a crash.
#include <gtest/gtest.h>

#include "daemon/service/skin_state_builder.h"
#include "tests/structured_light/synthetic_scan.h"

namespace vl::service {
namespace {

bool sameMat(const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && a.type() == b.type() &&
           (a.empty() || cv::countNonZero(a.reshape(1) != b.reshape(1)) == 0);
}

class SkinStateBuilderTest : public ::testing::Test {
protected:
    void SetUp() override {
        rig_ = test::syntheticRig({320, 256}, 340.0);
        // A sphere as large as a hand's dorsum is curved, as the left camera's scan sees it.
        const test::Surface sphere = test::sphereSurface({5, 0, 400}, 60);
        std::vector<cv::Point3f> points;
        for (int y = 0; y < rig_.left.size.height; ++y)
            for (int x = 0; x < rig_.left.size.width; ++x) {
                const cv::Vec3d ray = rig_.left.ray({double(x), double(y)});
                if (const auto hit = sphere.intersect({0, 0, 0}, ray)) {
                    const cv::Vec3d p = hit->distance * ray;
                    points.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]),
                                        static_cast<float>(p[2]));
                }
            }
        model_ = std::make_shared<const structured_light::SkinModel>(
            structured_light::SkinModel::build(points, rig_.left, {}));
        ASSERT_FALSE(model_->empty());
    }
    geometry::Rig rig_;
    std::shared_ptr<const structured_light::SkinModel> model_;
};

TEST_F(SkinStateBuilderTest, BuildsTheWarpsAndBothShadingMapsOfAScan) {
    SkinStateSettings settings;
    SkinStateReport report;
    const auto state = buildSkinState(rig_, model_, 7, settings, &report);
    ASSERT_NE(state, nullptr);
    EXPECT_EQ(state->scanId, 7u);
    EXPECT_EQ(state->model, model_);
    ASSERT_NE(state->surfaceWarp, nullptr);
    ASSERT_NE(state->planeWarp, nullptr);
    EXPECT_EQ(state->surfaceWarp->projectorSize, rig_.projector->size);
    // The sphere's near side lies 340-400 mm from the left camera.
    EXPECT_GT(state->medianDepthMm, 335.0);
    EXPECT_LT(state->medianDepthMm, 400.0);
    EXPECT_FALSE(state->shading[0].empty());
    EXPECT_FALSE(state->shading[1].empty());
    EXPECT_GT(report.skinShare, 0.2);
    EXPECT_TRUE(report.problems.empty()) << report.problems;
}

// Run under TSan too (runtime_test): the helper writes only the shading maps and their time.
TEST_F(SkinStateBuilderTest, TheShadingBesideTheWarpsGivesTheSameState) {
    SkinStateSettings one;
    one.threads = 1;
    SkinStateSettings two = one;
    two.threads = 2;
    SkinStateReport r1, r2;
    const auto a = buildSkinState(rig_, model_, 1, one, &r1);
    const auto b = buildSkinState(rig_, model_, 1, two, &r2);
    EXPECT_DOUBLE_EQ(a->medianDepthMm, b->medianDepthMm);
    EXPECT_TRUE(sameMat(a->surfaceWarp->map1, b->surfaceWarp->map1));
    EXPECT_TRUE(sameMat(a->surfaceWarp->map2, b->surfaceWarp->map2));
    EXPECT_TRUE(sameMat(a->planeWarp->map1, b->planeWarp->map1));
    for (size_t view = 0; view < 2; ++view) {
        ASSERT_FALSE(a->shading[view].empty());
        EXPECT_TRUE(sameMat(a->shading[view], b->shading[view])) << "view " << view;
    }
    EXPECT_GT(r2.shadingMs, 0.0);
    EXPECT_GT(r2.warpMs, 0.0);
}

TEST_F(SkinStateBuilderTest, ShadingOffMakesNoMaps) {
    SkinStateSettings settings;
    settings.shading = false;
    settings.threads = 2;
    SkinStateReport report;
    const auto state = buildSkinState(rig_, model_, 1, settings, &report);
    EXPECT_TRUE(state->shading[0].empty());
    EXPECT_TRUE(state->shading[1].empty());
    EXPECT_NE(state->surfaceWarp, nullptr);
    EXPECT_EQ(report.shadingMs, 0.0);
    EXPECT_TRUE(report.problems.empty()) << report.problems;
}

TEST_F(SkinStateBuilderTest, WhatCannotBeBuiltIsNamedAndTheRestKept) {
    SkinStateReport report;
    const auto none = buildSkinState(rig_, nullptr, 3, {}, &report);
    ASSERT_NE(none, nullptr);
    EXPECT_EQ(none->scanId, 3u);
    EXPECT_EQ(none->surfaceWarp, nullptr);
    EXPECT_DOUBLE_EQ(none->medianDepthMm, SkinStateSettings{}.workingDistanceMm);
    EXPECT_NE(report.problems.find("no skin model"), std::string::npos) << report.problems;

    // A model with no skin: nothing to shade, no skin under the projector; the plane at the
    // working distance still stands for the 2D overlay.
    SkinStateSettings settings;
    settings.workingDistanceMm = 333.0;
    settings.threads = 2;
    const auto empty = buildSkinState(rig_, std::make_shared<const structured_light::SkinModel>(),
                                      4, settings, &report);
    EXPECT_TRUE(empty->shading[0].empty());
    EXPECT_TRUE(empty->shading[1].empty());
    EXPECT_DOUBLE_EQ(empty->medianDepthMm, 333.0);
    EXPECT_NE(empty->planeWarp, nullptr);
    EXPECT_FALSE(report.problems.empty());
}

} // namespace
} // namespace vl::service
