// Scenes drawn from seeds: within the ranges the simulator promises, deterministic, and the
// plane kind at the tilt asked for; bit-identical renders.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>

#include "hal/io/capture_dir.h"
#include "hal/sim/ground_truth.h"
#include "hal/sim/scene.h"
#include "hal/sim/scene_ablation.h"
#include "hal/sim/scene_intersector.h"
#include "tests/sim/sim_checks.h"
#include "tests/support/test_support.h"

namespace vl::sim {
namespace {

namespace fs = std::filesystem;

SceneOptions smallOptions() {
    SceneOptions o;
    o.cameraSize = {640, 512};
    o.projectorSize = {640, 360};
    return o;
}

TEST(SimScene, RigIsTheOneTheIssueDescribes) {
    for (uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
        SceneOptions full;                          // 1280x1024 cameras, 1280x720 projector
        const Scene s = makePlaneScene(seed, full); // the rig of the seed, without a hand to draw
        const geometry::Rig& rig = s.rig();
        EXPECT_NEAR(rig.left.fx(), 2307.7, 0.03 * 2307.7);
        EXPECT_NEAR(rig.right.fx(), 2307.7, 0.03 * 2307.7);
        EXPECT_EQ(rig.left.size, cv::Size(1280, 1024));
        EXPECT_EQ(rig.projector->size, cv::Size(1280, 720));
        EXPECT_GE(rig.baselineMm(), 90);
        EXPECT_LE(rig.baselineMm(), 110);
        EXPECT_GE(s.layout.workingDistanceMm, 330);
        EXPECT_LE(s.layout.workingDistanceMm, 370);
        // Real distortion: a visible barrel at the corners.
        const cv::Point2d corner = rig.left.distortNormalized({0.28, 0.22});
        EXPECT_GT(cv::norm(corner - cv::Point2d(0.28, 0.22)) * rig.left.fx(), 3.0);
        // Converging: the right camera's axis turns towards the left one.
        const cv::Vec3d rightAxis = rig.leftToRight.R.t() * cv::Vec3d(0, 0, 1);
        EXPECT_LT(rightAxis[0], -0.1);
        // The projector sits between the cameras.
        const cv::Vec3d p = rig.leftToProjector->centre();
        const cv::Vec3d r = rig.leftToRight.centre();
        EXPECT_GT(p[0], 0.2 * r[0]);
        EXPECT_LT(p[0], 0.8 * r[0]);
        EXPECT_TRUE(rig.left.isValid() && rig.right.isValid() && rig.projector->isValid());
    }
}

TEST(SimScene, HandAndVeinsAreWithinTheirRanges) {
    for (uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u}) {
        const Scene s = makeHandScene(seed, smallOptions());
        const auto& veins = s.veins.veins();
        EXPECT_GE(veins.size(), 3u) << "seed " << seed;
        EXPECT_LE(veins.size(), 8u) << "seed " << seed;
        bool branched = false;
        for (const Vein& v : veins) {
            for (const VeinSample& p : v.samples) {
                EXPECT_GE(2 * p.radius, 1.5 - 1e-9);
                EXPECT_LE(2 * p.radius, 4.0 + 1e-9);
                // The true (closest-point) depth, not the design value.
                const cv::Vec2d uv = s.surface.closestUv(p.point);
                const double depth = cv::norm(p.point - s.surface.point(uv[0], uv[1]));
                EXPECT_NEAR(depth, p.depth, 1e-6);
                EXPECT_GE(p.depth, 0.95);
                EXPECT_LE(p.depth, 5.05);
            }
            if (v.parent >= 0) {
                branched = true;
                const Vein& parent = veins[static_cast<size_t>(v.parent)];
                EXPECT_EQ(cv::norm(v.samples.front().point -
                                   parent.samples[static_cast<size_t>(v.parentIndex)].point),
                          0.0);
            }
            // Smooth: consecutive segments turn by little.
            for (size_t k = 2; k < v.samples.size(); ++k) {
                const cv::Vec3d a = v.samples[k - 1].point - v.samples[k - 2].point;
                const cv::Vec3d b = v.samples[k].point - v.samples[k - 1].point;
                EXPECT_GT(a.dot(b) / (cv::norm(a) * cv::norm(b)),
                          std::cos(15.0 * std::numbers::pi / 180));
            }
        }
        EXPECT_TRUE(branched) << "seed " << seed << ": a tree, not a set of lines";
        // Relief of the skin the left camera sees: 10-25 mm between its low and high points
        // (2nd to 98th percentile).
        std::vector<double> heights;
        const SceneIntersector world(s, s.objectToWorld);
        const geometry::CameraModel& cam = s.rig().left;
        for (int y = 0; y < cam.size.height; y += 16)
            for (int x = 0; x < cam.size.width; x += 16) {
                const SceneHit h = world.cast({0, 0, 0}, cam.ray({double(x), double(y)}));
                // The back of the hand as the cameras see it: skin facing the rig.
                if (h.material == Material::Skin &&
                    -h.normal.dot(s.forward()) > std::cos(0.25 * std::numbers::pi))
                    heights.push_back(-h.objectPoint[2]);
            }
        ASSERT_GT(heights.size(), 200u);
        std::sort(heights.begin(), heights.end());
        const double relief =
            heights[heights.size() * 98 / 100] - heights[heights.size() * 2 / 100];
        EXPECT_GE(relief, 10) << "seed " << seed;
        EXPECT_LE(relief, 25) << "seed " << seed;
    }
}

TEST(SimScene, DeepVeinsHaveLowContrastAndWideBlur) {
    const Scene s = makeHandScene(4, smallOptions());
    const VeinOptics& o = s.veins.optics();
    EXPECT_LT(veinContrast(o, 0.75, 5.0), 0.05); // a few % for deep ones
    EXPECT_GT(veinContrast(o, 1.5, 1.0), 0.25);
    for (const Vein& v : s.veins.veins())
        for (const VeinSample& p : v.samples)
            EXPECT_NEAR(p.sigma, o.blurBaseMm + o.blurPerMm * p.depth, 1e-12);
}

TEST(SimScene, SameSeedSameSceneAndRigAcrossKinds) {
    const Scene a = makeHandScene(11, smallOptions());
    const Scene b = makeHandScene(11, smallOptions());
    ASSERT_EQ(a.veins.veins().size(), b.veins.veins().size());
    for (size_t i = 0; i < a.veins.veins().size(); ++i)
        EXPECT_EQ(a.veins.veins()[i].samples.back().point, b.veins.veins()[i].samples.back().point);
    SceneOptions po = smallOptions();
    po.planeTiltDeg = 30;
    const Scene p = makePlaneScene(11, po);
    const Scene c = makeBoardScene(11, smallOptions());
    EXPECT_EQ(a.rig().left.K, p.rig().left.K);
    EXPECT_EQ(a.rig().leftToProjector->t, c.rig().leftToProjector->t);
    const Scene other = makeHandScene(12, smallOptions());
    EXPECT_NE(a.rig().left.K, other.rig().left.K);
}

TEST(SimScene, PlaneHasTheRequestedTilt) {
    for (double tilt : {0.0, 25.0, 50.0}) {
        SceneOptions o = smallOptions();
        o.planeTiltDeg = tilt;
        o.planeAzimuthDeg = 30;
        const Scene s = makePlaneScene(5, o);
        const cv::Vec3d n = s.objectToWorld.R * cv::Vec3d(0, 0, 1);
        const double angle = std::acos(n.dot(s.forward())) * 180 / std::numbers::pi;
        EXPECT_NEAR(angle, tilt, 1e-9);
        // Every pixel of the left camera sees the plane, and the plane only.
        const SceneIntersector world(s, s.objectToWorld);
        const cv::Vec3d hit = world.cast({0, 0, 0}, s.rig().left.ray({320, 256})).point;
        EXPECT_NEAR(s.objectToWorld.inverse().apply(hit)[2], 0.0, 1e-6);
    }
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

TEST(SimCapture, RendersAreBitIdenticalForASeed) {
    CaptureSpec spec = test::smallHandSpec(21);
    spec.cameraSize = {320, 256};
    spec.projectorSize = {320, 180};
    spec.writeGroundTruth = false;
    const fs::path root = vl::test::scratchDir("sim_bit_identical");
    ASSERT_TRUE(renderCapture(spec, root / "a").ok());
    ASSERT_TRUE(renderCapture(spec, root / "b").ok());
    spec.seed = 22;
    ASSERT_TRUE(renderCapture(spec, root / "c").ok());
    // A complete capture appears in one step: no staging directory is left behind.
    for (const auto& e : fs::directory_iterator(root))
        EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos);
    int files = 0, differentSeedDiffers = 0;
    for (const auto& e : fs::recursive_directory_iterator(root / "a")) {
        if (!e.is_regular_file())
            continue;
        const fs::path rel = fs::relative(e.path(), root / "a");
        EXPECT_EQ(slurp(e.path()), slurp(root / "b" / rel)) << rel;
        if (rel.extension() == ".png")
            differentSeedDiffers += slurp(e.path()) != slurp(root / "c" / rel) ? 1 : 0;
        ++files;
    }
    EXPECT_GT(files, 40);
    EXPECT_GT(differentSeedDiffers, 40);
}

TEST(SimCapture, MotionSequenceHasPerFrameTruth) {
    CaptureSpec spec = test::smallHandSpec(5);
    spec.cameraSize = {320, 256};
    spec.projectorSize = {320, 180};
    spec.frames = 3;
    spec.fps = 2; // half a second apart: the hand moves visibly between frames
    spec.motion = "moving";
    spec.motionAmplitudeMm = 4;
    spec.writeGray = false;
    const fs::path dir = vl::test::scratchDir("sim_motion") / "capture";
    const Status s = renderCapture(spec, dir);
    ASSERT_TRUE(s.ok()) << s.error().message;
    auto gt = GroundTruth::load(dir);
    ASSERT_TRUE(gt.ok()) << gt.error().message;
    ASSERT_EQ(gt->frameCount(), 3);
    const auto v0 = gt->veins(0), v2 = gt->veins(2);
    const double shift = cv::norm(v2[0].points[10] - v0[0].points[10]);
    EXPECT_GT(shift, 0.3);
    EXPECT_LT(shift, 8.0);
    auto file2 = readVeinsJson(dir / "gt" / "frames" / "0002" / "veins.json");
    ASSERT_TRUE(file2.ok());
    EXPECT_LT(cv::norm((*file2)[0].points[10] - v2[0].points[10]), 1e-9);
    const auto t = test::triangulateTrueCentrelines(dir, 2);
    EXPECT_GT(t.points, 50);
    EXPECT_LT(t.maxErrorMm, 0.01);
    auto view2 = gt->view(io::View::Left, 2);
    ASSERT_TRUE(view2.ok()) << view2.error().message;
    auto view0 = gt->view(io::View::Left, 0);
    ASSERT_TRUE(view0.ok());
    cv::Mat diff;
    cv::absdiff(view0->handMask, view2->handMask, diff);
    EXPECT_GT(cv::countNonZero(diff), 100); // the hand moved in the image
}

TEST(SceneAblation, ReadsTheNamesOfThePartsAndRefusesOthersNamingThem) {
    const auto all = parseSceneAblation("noise,texture,tendons,marks");
    ASSERT_TRUE(all.ok()) << all.error().message;
    EXPECT_TRUE(all->tendons && all->marks && all->texture && all->noise);
    EXPECT_EQ(sceneAblationNames(*all), "tendons,marks,texture,noise");
    const auto none = parseSceneAblation("");
    ASSERT_TRUE(none.ok());
    EXPECT_FALSE(none->any());
    EXPECT_EQ(sceneAblationNames(*none), "");
    const auto one = parseSceneAblation("marks");
    ASSERT_TRUE(one.ok());
    EXPECT_EQ(*one, (SceneAblation{.tendons = false, .marks = true, .texture = false}));
    const auto quiet = parseSceneAblation("noise");
    ASSERT_TRUE(quiet.ok());
    EXPECT_EQ(*quiet, (SceneAblation{.noise = true}));
    const auto unknown = parseSceneAblation("tendons,veins");
    ASSERT_FALSE(unknown.ok());
    EXPECT_NE(unknown.error().message.find("'veins'"), std::string::npos)
        << unknown.error().message;
    EXPECT_FALSE(parseSceneAblation("tendons,").ok());
    EXPECT_FALSE(parseSceneAblation(",marks").ok());
}

// A part left out is zeroed after the seed's draws: the rest of the hand is the seed's own.
TEST(SimScene, AHandWithoutTendonsHasTheSameShapeLessTheirRelief) {
    SceneOptions without = smallOptions();
    without.without.tendons = true;
    const Scene a = makeHandScene(4, smallOptions());
    const Scene b = makeHandScene(4, without);
    ASSERT_EQ(a.hand.tendons().size(), b.hand.tendons().size());
    ASSERT_FALSE(a.hand.tendons().empty());
    for (size_t i = 0; i < a.hand.tendons().size(); ++i) {
        const HandRidge& ta = a.hand.tendons()[i];
        const HandRidge& tb = b.hand.tendons()[i];
        EXPECT_EQ(ta.a, tb.a);
        EXPECT_EQ(tb.amplitude, 0.0);
        // Halfway along the ridge its relief is gone and the rest of the height is unchanged.
        const cv::Vec2d mid = 0.5 * (ta.a + ta.b);
        EXPECT_NEAR(a.hand.height(mid[0], mid[1]) - b.hand.height(mid[0], mid[1]), ta.amplitude,
                    0.1 * ta.amplitude);
    }
    EXPECT_EQ(a.hand.height(a.hand.wristU() - 40, 0), b.hand.height(a.hand.wristU() - 40, 0));
    EXPECT_EQ(a.skin.marks().segmentCount(), b.skin.marks().segmentCount());
}

TEST(SimScene, AHandWithoutTendonsMarksAndTextureHasOneAlbedo) {
    SceneOptions without = smallOptions();
    without.without = {.tendons = true, .marks = true, .texture = true};
    const Scene a = makeHandScene(4, smallOptions());
    const Scene b = makeHandScene(4, without);
    EXPECT_GT(a.skin.marks().segmentCount(), 0u);
    EXPECT_EQ(b.skin.marks().segmentCount(), 0u);
    double minA = 1e9, maxA = 0, minB = 1e9, maxB = 0;
    for (double u = -60; u <= 60; u += 1.7)
        for (double v = -40; v <= 40; v += 1.3) {
            const double na = a.skin.at(u, v, 0.15).nir, nb = b.skin.at(u, v, 0.15).nir;
            minA = std::min(minA, na);
            maxA = std::max(maxA, na);
            minB = std::min(minB, nb);
            maxB = std::max(maxB, nb);
        }
    EXPECT_GT(maxA - minA, 0.05 * maxA); // the scene as it is varies
    EXPECT_EQ(minB, maxB);               // the ablated one does not
}

// The truth's surface queries answer for the scene the capture was rendered from: the depth of
// every true vein point below the skin they give is the depth the capture recorded.
void expectTruthDepthsAreItsSkins(const GroundTruth& gt) {
    int points = 0, off = 0;
    for (const TrueVein& v : gt.veins(0))
        for (size_t k = 0; k < v.points.size(); k += 4) {
            const auto skin = gt.closestSkinPoint(v.points[k]);
            ASSERT_TRUE(skin.has_value());
            ++points;
            off += std::abs(skin->distance - v.depthMm[k]) > 0.05 ? 1 : 0;
        }
    EXPECT_GT(points, 50);
    EXPECT_EQ(off, 0);
}

// A small hand capture of NIR frames and its truth (no Gray codes): what the truth tests need.
CaptureSpec smallTruthSpec() {
    CaptureSpec spec = test::smallHandSpec(4);
    spec.cameraSize = {320, 256};
    spec.projectorSize = {320, 180};
    spec.writeGray = false;
    return spec;
}

// The ground truth of a capture rendered without a part is that scene's.
TEST(SimCapture, ACaptureWithPartsLeftOutKeepsThemInItsGroundTruth) {
    CaptureSpec spec = smallTruthSpec();
    spec.without.tendons = true;
    const fs::path dir = vl::test::scratchDir("sim_without") / "capture";
    const Status s = renderCapture(spec, dir);
    ASSERT_TRUE(s.ok()) << s.error().message;
    auto gt = GroundTruth::load(dir);
    ASSERT_TRUE(gt.ok()) << gt.error().message;
    EXPECT_EQ(gt->without(), spec.without);
    expectTruthDepthsAreItsSkins(*gt);
    // A plane has no parts to leave out.
    spec.kind = CaptureKind::Plane;
    const Status plane = renderCapture(spec, vl::test::scratchDir("sim_without") / "plane");
    ASSERT_FALSE(plane.ok());
    EXPECT_NE(plane.error().message.find("--without tendons"), std::string::npos)
        << plane.error().message;
}

// Without the sensor noise the NIR frames of a still hand are the mean image: every frame the
// same, and the noisy frame scatters about it by the noise alone.
TEST(SimCapture, AStillHandWithoutNoiseRendersTheSameMeanFrameEachTime) {
    CaptureSpec spec = test::smallHandSpec(7);
    spec.cameraSize = {320, 256};
    spec.projectorSize = {320, 180};
    spec.frames = 2;
    spec.writeGray = false;
    spec.writeGroundTruth = false;
    const fs::path root = vl::test::scratchDir("sim_without_noise");
    ASSERT_TRUE(renderCapture(spec, root / "noisy").ok());
    spec.without.noise = true;
    ASSERT_TRUE(renderCapture(spec, root / "mean").ok());
    const auto frame = [&root](const char* which, int k) {
        char name[32];
        std::snprintf(name, sizeof name, "nir/left_%04d.png", k);
        auto image = io::readImage(root / which / name);
        EXPECT_TRUE(image.ok()) << image.error().message;
        return image.ok() ? *image : cv::Mat();
    };
    const cv::Mat mean0 = frame("mean", 0), mean1 = frame("mean", 1);
    const cv::Mat noisy0 = frame("noisy", 0), noisy1 = frame("noisy", 1);
    ASSERT_FALSE(mean0.empty() || mean1.empty() || noisy0.empty() || noisy1.empty());
    EXPECT_EQ(cv::norm(mean0, mean1, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(noisy0, noisy1, cv::NORM_INF), 3.0);
    // The noise of a frame is a few DN (shot noise of ~130 DN at gain 2 is ~2.6 DN): the mean
    // frame is the noisy one less its noise, not another image.
    const double rms = cv::norm(noisy0, mean0, cv::NORM_L2) / std::sqrt(double(mean0.total()));
    EXPECT_GT(rms, 0.5);
    EXPECT_LT(rms, 5.0);
}

// --hand-turn 90 lays the seed's hand across the baseline: the same hand, its axis turned by a
// quarter turn about the rig's axis, and a capture of it answers with that turned scene.
TEST(SimCapture, AHandTurnedAcrossTheBaselineKeepsItsTurnInItsGroundTruth) {
    SceneOptions turned = smallOptions();
    turned.handTurnDeg = 90;
    const Scene a = makeHandScene(4, smallOptions());
    const Scene b = makeHandScene(4, turned);
    const cv::Vec3d axisA = a.objectToWorld.R * cv::Vec3d(1, 0, 0);
    const cv::Vec3d axisB = b.objectToWorld.R * cv::Vec3d(1, 0, 0);
    EXPECT_NEAR(axisA.dot(axisB), 0.0, 1e-9); // a quarter turn apart
    EXPECT_NEAR(cv::norm(a.objectToWorld.t - b.objectToWorld.t), 0.0, 1e-9);
    EXPECT_EQ(a.hand.tendons().size(), b.hand.tendons().size()); // the seed's own hand

    CaptureSpec spec = smallTruthSpec();
    spec.handTurnDeg = 90;
    const fs::path dir = vl::test::scratchDir("sim_turned") / "capture";
    const Status s = renderCapture(spec, dir);
    ASSERT_TRUE(s.ok()) << s.error().message;
    auto gt = GroundTruth::load(dir);
    ASSERT_TRUE(gt.ok()) << gt.error().message;
    expectTruthDepthsAreItsSkins(*gt);
    // Only a hand is turned.
    spec.kind = CaptureKind::Plane;
    const Status plane = renderCapture(spec, vl::test::scratchDir("sim_turned") / "plane");
    ASSERT_FALSE(plane.ok());
    EXPECT_NE(plane.error().message.find("--hand-turn"), std::string::npos)
        << plane.error().message;
}

} // namespace
} // namespace vl::sim
