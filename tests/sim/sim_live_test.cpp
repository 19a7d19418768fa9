// The live SimRig: the projector's light reaches the NIR frames when it shows something during
// an exposure; renders are safe for the two views at once; the live frame is the capture's frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "hal/io/capture_dir.h"
#include "hal/sim/capture_renderer.h"
#include "hal/sim/live_sim_rig.h"
#include "tests/support/test_support.h"

namespace vl::sim {
namespace {

SimRigOptions smallRig(const std::string& motion = "still") {
    SimRigOptions o;
    o.seed = 3;
    o.motion = motion;
    o.cameraSize = {320, 256};
    o.projectorSize = {640, 360};
    return o;
}

class LiveRig : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        SimRigOptions o = smallRig("demo");
        o.restRenders = false; // the warp from the start pose, at every time
        auto r = SimRig::tryCreate(o);
        ASSERT_TRUE(r.ok()) << r.error().message;
        rig_ = std::move(*r).release();
    }
    static void TearDownTestSuite() {
        delete rig_;
        rig_ = nullptr;
    }
    static SimRig* rig_;
};
SimRig* LiveRig::rig_ = nullptr;

cv::Mat render(SimRig& rig, io::View view, double t, const Illumination& light) {
    cv::Mat out(rig.cameraSize(), CV_8UC1);
    rig.render(view, t, 0.008, 2.0, light, out);
    return out;
}

TEST_F(LiveRig, ProjectorLightDuringAnExposurePollutesTheFrame) {
    Illumination nir; // LEDs on, projector dark
    const cv::Mat clean = render(*rig_, io::View::Left, 1.0, nir);
    // The overlay: green vein lines on black, on screen for half the exposure.
    cv::Mat overlay(360, 640, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int k = 0; k < 6; ++k)
        cv::line(overlay, {100 + 80 * k, 60}, {140 + 70 * k, 300}, cv::Scalar(40, 255, 40), 6);
    Illumination polluted = nir;
    polluted.projectorCount = 1;
    polluted.projector[0] = {&overlay, 0.5};
    const cv::Mat dirty = render(*rig_, io::View::Left, 1.0, polluted);
    cv::Mat diff;
    cv::absdiff(dirty, clean, diff);
    double maxDiff = 0;
    cv::minMaxLoc(diff, nullptr, &maxDiff);
    EXPECT_GT(maxDiff, 60); // the overlay lines show in the NIR frame
    EXPECT_GT(cv::countNonZero(diff > 20), 500);
    // A frame of another size (a display configured at 854x480) still reaches the hand.
    cv::Mat small;
    cv::resize(overlay, small, {854, 480}, 0, 0, cv::INTER_NEAREST);
    Illumination scaled = nir;
    scaled.projectorCount = 1;
    scaled.projector[0] = {&small, 0.5};
    cv::absdiff(render(*rig_, io::View::Left, 1.0, scaled), clean, diff);
    EXPECT_GT(cv::countNonZero(diff > 20), 500);
    // A projector showing black during the exposure adds only its faint black level.
    Illumination black = nir;
    black.projectorCount = 1;
    black.projector[0] = {nullptr, 1.0};
    cv::absdiff(render(*rig_, io::View::Left, 1.0, black), clean, diff);
    EXPECT_LT(cv::mean(diff)[0], 0.5);
    // The same exposure renders the same frame; another time, other noise.
    EXPECT_EQ(cv::countNonZero(render(*rig_, io::View::Left, 1.0, nir) != clean), 0);
    EXPECT_GT(cv::countNonZero(render(*rig_, io::View::Left, 1.1, nir) != clean), 1000);
}

TEST_F(LiveRig, BothViewsRenderConcurrentlyAsTheyDoAlone) {
    Illumination light;
    std::vector<cv::Mat> alone;
    for (int i = 0; i < 6; ++i)
        alone.push_back(
            render(*rig_, i % 2 ? io::View::Right : io::View::Left, 0.1 * i + 3.2, light));
    std::vector<cv::Mat> together(6);
    std::thread right([&] {
        for (int i = 1; i < 6; i += 2)
            together[static_cast<size_t>(i)] = render(*rig_, io::View::Right, 0.1 * i + 3.2, light);
    });
    for (int i = 0; i < 6; i += 2)
        together[static_cast<size_t>(i)] = render(*rig_, io::View::Left, 0.1 * i + 3.2, light);
    right.join();
    for (int i = 0; i < 6; ++i)
        EXPECT_EQ(
            cv::countNonZero(alone[static_cast<size_t>(i)] != together[static_cast<size_t>(i)]), 0)
            << i;
}

// How far the left image's centre moved at time t by the rig's motion warp (which maps this
// frame's pixel to the rest pixel: the image moved by minus that); NaN if not a LiveSimRig.
cv::Point2d imageShiftAt(SimRig& rig, double t) {
    auto* live = dynamic_cast<LiveSimRig*>(&rig);
    if (!live) {
        ADD_FAILURE() << "not a LiveSimRig";
        return {std::nan(""), std::nan("")};
    }
    const cv::Vec3d c = live->motionWarp(io::View::Left, t) * cv::Vec3d(160, 128, 1);
    return {160 - c[0] / c[2], 128 - c[1] / c[2]};
}

TEST_F(LiveRig, MovingHandMovesInTheImage) {
    EXPECT_FALSE(rig_->isMoving(1.0));
    EXPECT_TRUE(rig_->isMoving(3.5));
    Illumination light;
    // Mean images (the noise would hide a small shift): compare by phase correlation.
    const cv::Mat a = render(*rig_, io::View::Left, 0.5, light);
    const cv::Mat b = render(*rig_, io::View::Left, 5.0, light); // after the first move
    cv::Mat fa, fb;
    a.convertTo(fa, CV_32F);
    b.convertTo(fb, CV_32F);
    const cv::Point2d shift = cv::phaseCorrelate(fa, fb);
    const cv::Point2d expected = imageShiftAt(*rig_, 5.0 + 0.004);
    EXPECT_GT(cv::norm(expected), 1.0);
    EXPECT_LT(cv::norm(shift - expected), 1.0) << shift << " vs " << expected;
}

TEST_F(LiveRig, MovingHandCarriesTheProjectorsLightWithIt) {
    // A scan's check frame (white, LEDs off) on a moved hand shows the move, as the camera
    // would: the scan's motion check sees it and abandons the scan.
    const cv::Mat white(360, 640, CV_8UC3, cv::Scalar::all(255));
    Illumination lit;
    lit.nirLedFraction = 0.0;
    lit.projectorCount = 1;
    lit.projector[0] = {&white, 1.0};
    cv::Mat fa, fb;
    render(*rig_, io::View::Left, 0.5, lit).convertTo(fa, CV_32F);
    render(*rig_, io::View::Left, 5.0, lit).convertTo(fb, CV_32F);
    const cv::Point2d shift = cv::phaseCorrelate(fa, fb);
    const cv::Point2d expected = imageShiftAt(*rig_, 5.0 + 0.004);
    ASSERT_GT(cv::norm(expected), 1.0);
    EXPECT_LT(cv::norm(shift - expected), 1.0) << shift << " vs " << expected;
}

TEST_F(LiveRig, MotionWarpKeepsVeinsWithinAFractionOfAPixel) {
    // Where the warp puts each vein point of the moved hand against where it really is.
    auto* live = dynamic_cast<LiveSimRig*>(rig_);
    ASSERT_NE(live, nullptr);
    const Scene& scene = live->scene();
    const double scale = 1280.0 / scene.options.cameraSize.width; // errors in full-size pixels
    for (double t : {3.75, 4.5, 5.0}) { // mid-move, end of move, resting at the new place
        const cv::Matx33d H = live->motionWarp(io::View::Left, t);
        const geometry::RigidTransform moved = live->handPose(t);
        double sum = 0, worst = 0;
        int n = 0;
        for (const Vein& v : scene.veins.veins())
            for (const VeinSample& p : v.samples) {
                const cv::Point2d rest =
                    scene.rig().left.project(scene.objectToWorld.apply(p.point));
                const cv::Point2d now = scene.rig().left.project(moved.apply(p.point));
                const cv::Vec3d w = H * cv::Vec3d(now.x, now.y, 1);
                const double e = scale * cv::norm(cv::Point2d(w[0] / w[2], w[1] / w[2]) - rest);
                sum += e;
                worst = std::max(worst, e);
                ++n;
            }
        std::printf("t %.2f s: warp error on the veins mean %.3f px, max %.3f px (full size)\n", t,
                    sum / n, worst);
        EXPECT_LT(sum / n, 0.5);
        EXPECT_LT(worst, 1.0);
    }
}

TEST(LiveRigVsCapture, TheLiveFrameIsTheCapturedFrame) {
    // Same seed, same size, same exposure: the live render and the capture's NIR frame are the
    // same image up to noise.
    auto rig = SimRig::tryCreate(smallRig("still"));
    ASSERT_TRUE(rig.ok());
    CaptureSpec spec;
    spec.seed = 3;
    spec.cameraSize = {320, 256};
    spec.projectorSize = {640, 360};
    spec.writeGray = false;
    spec.writeGroundTruth = false;
    const auto dir = vl::test::scratchDir("sim_live_vs_capture") / "c";
    ASSERT_TRUE(renderCapture(spec, dir).ok());
    auto captured = io::readImage(dir / "nir" / "left_0000.png");
    ASSERT_TRUE(captured.ok());
    cv::Mat live(spec.cameraSize, CV_8UC1);
    (*rig)->render(io::View::Left, 0, 0.008, 2.0, Illumination{}, live);
    cv::Mat a, b;
    cv::GaussianBlur(live, a, {0, 0}, 2);
    cv::GaussianBlur(*captured, b, {0, 0}, 2);
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    EXPECT_LT(cv::mean(diff)[0], 1.0);
    EXPECT_EQ((*rig)->calibration().left.K, cv::Matx33d((*rig)->calibration().left.K));
}

TEST(LiveRigOptions, BadOptionsAreRefused) {
    auto o = smallRig("sideways");
    auto r = SimRig::tryCreate(o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("sideways"), std::string::npos);
    EXPECT_EQ(SimRig::create(o), nullptr);
}

} // namespace
} // namespace vl::sim
