// Real images: OpenCV's 13 stereo board pairs (../shared/data/opencv_stereo), against the figures
// OpenCV 4.6's own routines give on the same files (the data set's README): standard model,
// 11x11 sub-pixel refinement, RMS left / right / stereo 0.4079 / 0.4578 / 0.4438 px, mean
// epipolar error 0.145 px.
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/calibration/corner_detector.h"
#include "pipeline/calibration/cross_validation.h"
#include "pipeline/calibration/stereo_calibration.h"
#include "tests/support/test_support.h"

namespace vl::calibration {
namespace {

constexpr int kPairs[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14};
const Chessboard kBoard{9, 6, 1.0};

std::vector<StereoView> loadViews(const std::filesystem::path& dir) {
    std::vector<StereoView> views;
    for (int id : kPairs) {
        StereoView v;
        for (const char* side : {"left", "right"}) {
            char name[32];
            std::snprintf(name, sizeof name, "%s%02d.jpg", side, id);
            const cv::Mat image = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
            EXPECT_FALSE(image.empty()) << name;
            auto corners = detectChessboard(image, kBoard);
            EXPECT_TRUE(corners.has_value()) << name;
            if (!corners)
                continue;
            (side[0] == 'l' ? v.left : v.right) = BoardView{name, corners->corners, image.size()};
        }
        views.push_back(std::move(v));
    }
    return views;
}

// OpenCV's routines used all 13 pairs; so does this comparison.
StereoCalibrationParams keepAll() {
    StereoCalibrationParams p;
    p.camera.outlierFactor = std::numeric_limits<double>::infinity();
    return p;
}

void printPairs(const StereoCalibration& cal) {
    for (const ViewReport& r : cal.pairs)
        std::printf("  %-26s %6.3f px  %s%s\n", r.name.c_str(), r.rmsPx, r.used ? "" : "LEFT OUT ",
                    r.note.c_str());
}

TEST(OpenCvStereo, MatchesOpenCvsOwnFigures) {
    VL_REQUIRE_DATA(dir, "opencv_stereo");
    const std::vector<StereoView> views = loadViews(dir);
    auto cal = calibrateStereo(views, kBoard, {640, 480}, {640, 480}, keepAll());
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    std::printf("opencv_stereo: rms left %.4f right %.4f stereo %.4f px, epipolar mean %.4f "
                "rms %.4f px, pairs %d, reordered %d\n",
                cal->left.rmsPx, cal->right.rmsPx, cal->rmsPx, cal->epipolar.mean,
                cal->epipolar.rms, cal->pairsUsed, cal->reorderedPairs);
    printPairs(*cal);
    EXPECT_EQ(cal->pairsUsed, 13);
    EXPECT_NEAR(cal->left.rmsPx, 0.4079, 0.02 * 0.4079);
    EXPECT_NEAR(cal->right.rmsPx, 0.4578, 0.02 * 0.4578);
    EXPECT_NEAR(cal->rmsPx, 0.4438, 0.02 * 0.4438);
    EXPECT_LE(cal->epipolar.mean, 0.2);
    // The sample's geometry: fx about 536 (README), a baseline of about 3.34 squares.
    EXPECT_NEAR(cal->rig.left.fx(), 536.0, 5.0);
    EXPECT_NEAR(cal->rig.baselineMm(), 3.34, 0.05);
}

TEST(OpenCvStereo, FixedIntrinsicsReproduceTheEpipolarReference) {
    VL_REQUIRE_DATA(dir, "opencv_stereo");
    const std::vector<StereoView> views = loadViews(dir);
    StereoCalibrationParams params = keepAll();
    params.refineIntrinsics = false;
    auto cal = calibrateStereo(views, kBoard, {640, 480}, {640, 480}, params);
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    std::printf("opencv_stereo, intrinsics fixed: rms stereo %.4f px, epipolar mean %.4f px\n",
                cal->rmsPx, cal->epipolar.mean);
    EXPECT_NEAR(cal->rmsPx, 0.4469, 0.02 * 0.4469);
    EXPECT_NEAR(cal->epipolar.mean, 0.145, 0.02 * 0.145);
}

// By default the pair 02 is left out: its board is visibly bent (a hand-held clipboard), and its
// corners are 1.2 px off the best plane in both cameras where the other pairs are at 0.15 - 0.6;
// and single corners far off the fit are left out of their views.
TEST(OpenCvStereo, NamesTheBentBoardAsAnOutlier) {
    VL_REQUIRE_DATA(dir, "opencv_stereo");
    const std::vector<StereoView> views = loadViews(dir);
    auto cal = calibrateStereo(views, kBoard, {640, 480}, {640, 480});
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    std::printf("opencv_stereo, outliers left out: rms left %.4f right %.4f stereo %.4f px, "
                "epipolar mean %.4f max %.4f px, pairs %d, corners left out %d + %d\n",
                cal->left.rmsPx, cal->right.rmsPx, cal->rmsPx, cal->epipolar.mean,
                cal->epipolar.max, cal->pairsUsed, cal->left.cornersLeftOut,
                cal->right.cornersLeftOut);
    printPairs(*cal);
    EXPECT_EQ(cal->pairsUsed, 12);
    EXPECT_FALSE(cal->pairs[1].used);
    EXPECT_NE(cal->pairs[1].note.find("outlier"), std::string::npos);
    EXPECT_LT(cal->rmsPx, 0.3);
    EXPECT_LE(cal->epipolar.mean, 0.2);
    // right05.jpg's first column of corners lies next to the board's edge, which their 23 x 23
    // refinement windows reach: kept, they are up to 3.9 px off their epipolar lines.
    EXPECT_GE(cal->right.cornersLeftOut, 3);
    EXPECT_LT(cal->epipolar.max, 1.5);
}

// Which model the data supports: the rational model's extra terms lower the fit RMS a little and
// raise the error on views it has not seen, in both cameras.
TEST(OpenCvStereo, StandardModelGeneralisesBetterThanRational) {
    VL_REQUIRE_DATA(dir, "opencv_stereo");
    const std::vector<StereoView> views = loadViews(dir);
    for (int side = 0; side < 2; ++side) {
        std::vector<BoardView> camera;
        for (const StereoView& v : views)
            camera.push_back(side == 0 ? *v.left : *v.right);
        auto standard = heldOutError(camera, kBoard, {640, 480}, DistortionModel::Standard);
        auto rational = heldOutError(camera, kBoard, {640, 480}, DistortionModel::Rational);
        ASSERT_TRUE(standard.ok() && rational.ok());
        std::printf("%s camera: standard fit %.4f held-out %.4f px; rational fit %.4f held-out "
                    "%.4f px\n",
                    side == 0 ? "left" : "right", standard->fitRmsPx, standard->heldOutRmsPx,
                    rational->fitRmsPx, rational->heldOutRmsPx);
        EXPECT_LT(rational->fitRmsPx, standard->fitRmsPx);
        EXPECT_LT(standard->heldOutRmsPx, rational->heldOutRmsPx);
    }
}

} // namespace
} // namespace vl::calibration
