// A small hand capture, rendered once for the suite: its layout, and that its images and ground
// truth agree (triangulation, Gray decoding, vein positions) while a naive filter struggles.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "hal/io/capture_dir.h"
#include "hal/sim/ground_truth.h"
#include "hal/sim/scene.h"
#include "hal/sim/view_maps.h"
#include "tests/sim/sim_checks.h"
#include "tests/support/test_support.h"

namespace vl::sim {
namespace {

namespace fs = std::filesystem;

class SmallHandCapture : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = new fs::path(test::cachedCapture("small_hand_3", test::smallHandSpec(3)));
    }
    static void TearDownTestSuite() {
        delete dir_;
        dir_ = nullptr;
    }
    static const fs::path& dir() { return *dir_; }
    static fs::path* dir_;
};
fs::path* SmallHandCapture::dir_ = nullptr;

TEST_F(SmallHandCapture, IsAValidCaptureDirectoryWithGroundTruth) {
    auto c = io::openCapture(dir());
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(c->nirFrames, std::vector<int>{0});
    ASSERT_TRUE(c->gray.has_value());
    EXPECT_EQ(c->grayViews.size(), 2u);
    EXPECT_EQ(c->gray->pixelsPerCode(), 2);
    auto rig = c->calib.rig("calib.yaml");
    ASSERT_TRUE(rig.ok());
    EXPECT_TRUE(rig->hasProjector());
    auto nir = io::loadNir(*c, io::View::Right, 0);
    ASSERT_TRUE(nir.ok()) << nir.error().message;
    EXPECT_EQ(nir->size(), cv::Size(640, 512));
    for (const char* f : {"scene.json", "calib.yaml", "veins.json", "centrelines_2d.json",
                          "skin.ply", "projector_vein_mask.png", "projector_hand_mask.png",
                          "left_hand_mask.png", "left_vein_mask.png", "left_vein_tube_mask.png",
                          "left_centreline.png", "left_projector_lit.png", "right_vein_mask.png"})
        EXPECT_TRUE(fs::is_regular_file(dir() / "gt" / f)) << f;
}

TEST_F(SmallHandCapture, GroundTruthLoadsAndIsConsistent) {
    auto gt = GroundTruth::load(dir());
    ASSERT_TRUE(gt.ok()) << gt.error().message;
    EXPECT_EQ(gt->kind(), CaptureKind::Hand);
    EXPECT_EQ(gt->frameCount(), 1);
    EXPECT_DOUBLE_EQ(gt->visibilityFloor(), 0.02);
    const auto veins = gt->veins();
    ASSERT_GE(veins.size(), 3u);
    ASSERT_LE(veins.size(), 8u);
    // Each vein point's stated depth is its distance to the nearest skin point, and it is
    // below the skin.
    for (const TrueVein& v : veins)
        for (size_t k = 0; k < v.points.size(); k += 7) {
            const auto near = gt->closestSkinPoint(v.points[k]);
            ASSERT_TRUE(near.has_value());
            EXPECT_NEAR(near->distance, v.depthMm[k], 1e-3);
            EXPECT_GT(near->distance, 0.9);
        }
    auto left = gt->view(io::View::Left);
    ASSERT_TRUE(left.ok()) << left.error().message;
    EXPECT_GT(cv::countNonZero(left->veinMask), 500);
    EXPECT_GT(cv::countNonZero(left->handMask), 50000);
    // Visible veins are a subset of all veins, and of the hand.
    cv::Mat outside;
    cv::bitwise_and(left->veinMask, ~left->veinTubeMask, outside);
    EXPECT_EQ(cv::countNonZero(outside), 0);
    cv::bitwise_and(left->veinMask, ~left->handMask, outside);
    EXPECT_EQ(cv::countNonZero(outside), 0);
    EXPECT_GT(cv::countNonZero(gt->projectorVeinMask()), 200);
    // A pixel inside the hand mask sees skin, one outside sees the table.
    for (int y = 0; y < left->handMask.rows; y += 37)
        for (int x = 0; x < left->handMask.cols; x += 41) {
            const auto hit = gt->skinAlongPixel(io::View::Left, {double(x), double(y)});
            ASSERT_TRUE(hit.has_value());
            EXPECT_EQ(hit->onHand, left->handMask.at<uint8_t>(y, x) != 0) << x << "," << y;
        }
}

TEST_F(SmallHandCapture, TriangulatingTrueCentrelinesRecoversTrueVeins) {
    const auto r = test::triangulateTrueCentrelines(dir());
    RecordProperty("points", r.points);
    RecordProperty("max_error_um", static_cast<int>(r.maxErrorMm * 1000));
    std::printf("triangulation: %d points, max error %.2e mm, mean %.2e mm\n", r.points,
                r.maxErrorMm, r.meanErrorMm);
    EXPECT_GT(r.points, 100);
    EXPECT_LT(r.maxErrorMm, 0.01);
}

TEST_F(SmallHandCapture, RenderedVeinsLieOnTheirTrueCentrelines) {
    // The darkening a vein causes (noise-free, from the renderer's own maps) must be centred on
    // the projection of its 3D centreline, in both views.
    auto gt = GroundTruth::load(dir());
    ASSERT_TRUE(gt.ok());
    const CaptureSpec spec = test::smallHandSpec(3);
    SceneOptions so;
    so.cameraSize = spec.cameraSize;
    so.projectorSize = spec.projectorSize;
    const Scene scene = makeHandScene(spec.seed, so);
    const auto veins = gt->veins();
    for (io::View view : {io::View::Left, io::View::Right}) {
        const Viewpoint vp = cameraViewpoint(scene, view);
        ViewMapsRequest req;
        req.shading = false;
        req.groundTruth = true;
        const ViewMaps maps =
            computeViewMaps(scene, vp, ViewRays(vp.model), scene.objectToWorld, req);
        auto truth = gt->view(view);
        ASSERT_TRUE(truth.ok());
        int tested = 0, centred = 0;
        for (size_t i = 0; i < veins.size(); ++i) {
            const Centreline2d& c = truth->centrelines[i];
            for (size_t k = 8; k + 8 < c.size(); ++k) {
                if (!c[k] || !c[k - 2] || !c[k + 2])
                    continue;
                // Only where no other vein is near (their darkening would shift the centroid).
                bool alone = true;
                for (size_t j = 0; j < veins.size() && alone; ++j)
                    for (size_t m = 0; j != i && m < veins[j].points.size() && alone; ++m)
                        alone = cv::norm(veins[j].points[m] - veins[i].points[k]) > 7;
                if (!alone)
                    continue;
                const cv::Point2d t = *c[k + 2] - *c[k - 2];
                const cv::Point2d n = cv::Point2d(-t.y, t.x) / cv::norm(t);
                double sw = 0, swx = 0;
                for (double s = -8; s <= 8; s += 0.25) {
                    const cv::Point2f p(static_cast<float>(c[k]->x + s * n.x),
                                        static_cast<float>(c[k]->y + s * n.y));
                    cv::Mat patch;
                    cv::getRectSubPix(maps.transmission, {1, 1}, p, patch);
                    const double dark = 1.0 - patch.at<float>(0, 0);
                    sw += dark;
                    swx += dark * s;
                }
                if (sw <= 0)
                    continue;
                ++tested;
                centred += std::abs(swx / sw) < 0.25 ? 1 : 0;
            }
        }
        std::printf("%s: %d of %d isolated centreline points centred within 0.25 px\n",
                    io::viewName(view), centred, tested);
        ASSERT_GT(tested, 20);
        EXPECT_GT(static_cast<double>(centred) / tested, 0.9);
    }
}

TEST_F(SmallHandCapture, GrayCodesDecodeToTrueProjectorCoordinates) {
    const auto r = test::decodeAgainstTruth(dir(), 2);
    std::printf(
        "gray decode: %d lit hand pixels, %.2f %% within one stripe, %.2f %% exact stripe\n",
        r.litHandPixels, 100 * r.withinOneStripe, 100 * r.exactStripe);
    EXPECT_GT(r.litHandPixels, 5000);
    EXPECT_GT(r.withinOneStripe, 0.95);
}

TEST_F(SmallHandCapture, PlainRidgeFilterIsFarFromPerfect) {
    const auto r = test::ridgeFilterDice(dir());
    std::printf(
        "single-scale ridge filter: best Dice %.3f (sigma %.0f px at full size), %d vein px\n",
        r.bestDice, r.bestSigma, r.veinPixels);
    // The veins are there to be found...
    EXPECT_GT(r.bestDice, 0.1);
    // ...but not by a naive filter, even with an oracle threshold.
    EXPECT_LT(r.bestDice, 0.7);
}

TEST_F(SmallHandCapture, SkinPlyHoldsThePointsOfTheSkin) {
    std::ifstream in(dir() / "gt" / "skin.ply", std::ios::binary);
    std::string line;
    size_t vertices = 0;
    while (std::getline(in, line) && line != "end_header")
        if (line.rfind("element vertex ", 0) == 0)
            vertices = std::stoul(line.substr(15));
    ASSERT_GT(vertices, 10000u);
    auto gt = GroundTruth::load(dir());
    ASSERT_TRUE(gt.ok());
    const std::streamoff data = in.tellg();
    int checked = 0;
    for (size_t i = 0; i < vertices; i += vertices / 25, ++checked) {
        float v[6];
        in.seekg(data + static_cast<std::streamoff>(i * sizeof v));
        in.read(reinterpret_cast<char*>(v), sizeof v);
        ASSERT_TRUE(in.good());
        const auto near = gt->closestSkinPoint({v[0], v[1], v[2]});
        ASSERT_TRUE(near.has_value());
        EXPECT_LT(std::abs(near->distance), 1e-3);
        EXPECT_NEAR(cv::Vec3d(v[3], v[4], v[5]).dot(near->normal), 1.0, 1e-4);
    }
    EXPECT_GE(checked, 25);
}

} // namespace
} // namespace vl::sim
