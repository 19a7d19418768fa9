// The camera pair from synthetic corners: pose accuracy, corner order, moved boards, epipolar
// error.
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "pipeline/calibration/epipolar_error.h"
#include "pipeline/calibration/stereo_calibration.h"
#include "tests/calibration/synthetic_views.h"

namespace vl::calibration {
namespace {

const Chessboard kBoard{9, 7, 20.0};

struct StereoScene {
    geometry::Rig truth;
    std::vector<StereoView> views;
};

StereoScene makeStereo(int count, unsigned seed, double sigma = 0.1) {
    std::mt19937 rng(seed);
    StereoScene s;
    s.truth.left = test::syntheticCamera({1280, 1024}, 1400.0, {-0.1, 0.05, 0.0, 0.0, 0.0});
    s.truth.right = test::syntheticCamera({1280, 1024}, 1410.0, {-0.11, 0.06, 0.0, 0.0, 0.0});
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(0.01, 0.2, 0.005), R); // converging by about 11.5 degrees
    s.truth.leftToRight = {R, cv::Vec3d(-70.0, 0.5, 7.0)};
    // Poses that both cameras see whole.
    auto poses = test::boardPoses(s.truth.left, kBoard, 350.0, 35.0, 30 * count, rng);
    for (const auto& pose : poses) {
        if (static_cast<int>(s.views.size()) == count)
            break;
        const geometry::RigidTransform inRight = s.truth.leftToRight.after(pose);
        bool inside = true;
        for (const cv::Point3f& p : kBoard.objectPoints())
            inside = inside && s.truth.right.contains(
                                   s.truth.right.project(inRight.apply({p.x, p.y, p.z})), 20.0);
        if (!inside)
            continue;
        const std::string n = std::to_string(s.views.size());
        StereoView v;
        v.left = test::projectBoard(s.truth.left, pose, kBoard, sigma, rng, "left" + n);
        v.right = test::projectBoard(s.truth.right, inRight, kBoard, sigma, rng, "right" + n);
        s.views.push_back(std::move(v));
    }
    return s;
}

TEST(StereoCalibration, RecoversThePose) {
    const StereoScene s = makeStereo(12, 11);
    ASSERT_EQ(s.views.size(), 12u);
    auto cal = calibrateStereo(s.views, kBoard, {1280, 1024}, {1280, 1024});
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    EXPECT_EQ(cal->pairsUsed, 12);
    EXPECT_LT(test::rotationErrorDeg(cal->rig.leftToRight.R, s.truth.leftToRight.R), 0.08);
    EXPECT_NEAR(cal->rig.baselineMm(), s.truth.baselineMm(), 0.3);
    EXPECT_NEAR(cal->rig.right.fx(), s.truth.right.fx(), 0.002 * s.truth.right.fx());
    EXPECT_NEAR(cal->rmsPx, 0.1 * std::sqrt(2.0), 0.02); // RMS of 2D errors, 0.1 px per axis
    // 0.1 px of noise per axis puts a point 0.11 px from its line on average.
    EXPECT_LT(cal->epipolar.mean, 0.13);
}

TEST(StereoCalibration, TurnsTheRightCornerOrderWhereTheCamerasDisagree) {
    StereoScene s = makeStereo(10, 12);
    for (int i : {1, 6})
        std::reverse(s.views[static_cast<size_t>(i)].right->corners.begin(),
                     s.views[static_cast<size_t>(i)].right->corners.end());
    auto cal = calibrateStereo(s.views, kBoard, {1280, 1024}, {1280, 1024});
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    EXPECT_EQ(cal->reorderedPairs, 2);
    EXPECT_EQ(cal->pairsUsed, 10);
    EXPECT_NE(cal->pairs[6].note.find("180"), std::string::npos);
    EXPECT_LT(test::rotationErrorDeg(cal->rig.leftToRight.R, s.truth.leftToRight.R), 0.08);
}

TEST(StereoCalibration, LeavesOutAPairWhoseBoardMoved) {
    StereoScene s = makeStereo(10, 13);
    // The right image of pair 3 shows the board of pair 4.
    s.views[3].right = s.views[4].right;
    s.views[3].right->name = "right3";
    auto cal = calibrateStereo(s.views, kBoard, {1280, 1024}, {1280, 1024});
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    EXPECT_FALSE(cal->pairs[3].used);
    EXPECT_EQ(cal->pairsUsed, 9);
    EXPECT_LT(test::rotationErrorDeg(cal->rig.leftToRight.R, s.truth.leftToRight.R), 0.08);
}

TEST(StereoCalibration, SkipsPairsWithoutTheBoardAndNeedsThree) {
    StereoScene s = makeStereo(4, 14);
    s.views[0].right.reset();
    s.views[2].left.reset();
    auto cal = calibrateStereo(s.views, kBoard, {1280, 1024}, {1280, 1024});
    ASSERT_FALSE(cal.ok()); // 3 views per camera, but only 2 pairs
    EXPECT_EQ(cal.error().kind, ErrorKind::BadInput);
    EXPECT_NE(cal.error().message.find("stereo pair"), std::string::npos) << cal.error().message;
}

TEST(StereoCalibration, FixedIntrinsicsFitOnlyThePose) {
    const StereoScene s = makeStereo(6, 15);
    auto ext = calibrateStereoExtrinsics(s.views, kBoard, s.truth.left, s.truth.right);
    ASSERT_TRUE(ext.ok()) << ext.error().message;
    EXPECT_LT(test::rotationErrorDeg(ext->leftToRight.R, s.truth.leftToRight.R), 0.08);
    EXPECT_NEAR(cv::norm(ext->leftToRight.t), s.truth.baselineMm(), 0.3);
}

TEST(EpipolarError, MeasuresDistanceToTheEpipolarLine) {
    const StereoScene s = makeStereo(1, 16, 0.0);
    ASSERT_EQ(s.views.size(), 1u);
    const auto& l = s.views[0].left->corners;
    std::vector<cv::Point2f> r = s.views[0].right->corners;
    auto exact = epipolarDistances(s.truth.left, s.truth.right, s.truth.leftToRight, l, r);
    ASSERT_EQ(exact.size(), l.size());
    for (double d : exact)
        EXPECT_LT(d, 1e-3);
    // The pair is nearly rectified (baseline along x): moving the right points down by 1 px moves
    // them about 1 px off their lines in the right image; the average over both images is about 1.
    for (cv::Point2f& p : r)
        p.y += 1.0f;
    auto shifted = epipolarDistances(s.truth.left, s.truth.right, s.truth.leftToRight, l, r);
    for (double d : shifted)
        EXPECT_NEAR(d, 1.0, 0.25);
}

} // namespace
} // namespace vl::calibration
