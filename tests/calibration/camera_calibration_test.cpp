// One camera from synthetic corners with an exact truth: accuracy, outliers, refused input.
#include <gtest/gtest.h>

#include "pipeline/calibration/camera_calibration.h"
#include "tests/calibration/synthetic_views.h"

namespace vl::calibration {
namespace {

const Chessboard kBoard{9, 7, 20.0};

struct Scene {
    geometry::CameraModel truth;
    std::vector<BoardView> views;
};

Scene makeScene(int count, double tiltDeg, double sigma, unsigned seed,
                std::vector<double> dist = {-0.12, 0.08, 0.0004, -0.0003, 0.0}) {
    std::mt19937 rng(seed);
    Scene s;
    s.truth = test::syntheticCamera({1280, 1024}, 1400.0, std::move(dist));
    const auto poses = test::boardPoses(s.truth, kBoard, 350.0, tiltDeg, count, rng);
    for (size_t i = 0; i < poses.size(); ++i)
        s.views.push_back(
            test::projectBoard(s.truth, poses[i], kBoard, sigma, rng, "v" + std::to_string(i)));
    return s;
}

TEST(CameraCalibration, RecoversTheIntrinsics) {
    const Scene s = makeScene(12, 40.0, 0.1, 1);
    ASSERT_EQ(s.views.size(), 12u);
    auto cal = calibrateCamera(s.views, kBoard, s.truth.size);
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    EXPECT_NEAR(cal->rmsPx, 0.1 * std::sqrt(2.0), 0.02); // RMS of 2D errors, 0.1 px per axis
    EXPECT_NEAR(cal->camera.fx(), s.truth.fx(), 0.002 * s.truth.fx());
    EXPECT_NEAR(cal->camera.fy(), s.truth.fy(), 0.002 * s.truth.fy());
    EXPECT_NEAR(cal->camera.K(0, 2), s.truth.K(0, 2), 2.0);
    EXPECT_NEAR(cal->camera.K(1, 2), s.truth.K(1, 2), 2.0);
    EXPECT_EQ(cal->camera.dist.size(), 5u);
    EXPECT_EQ(cal->used.size(), 12u);
    for (const ViewReport& v : cal->views)
        EXPECT_TRUE(v.used);
}

TEST(CameraCalibration, RationalModelHasEightCoefficients) {
    const Scene s = makeScene(12, 40.0, 0.1, 2);
    CameraCalibrationParams p;
    p.model = DistortionModel::Rational;
    auto cal = calibrateCamera(s.views, kBoard, s.truth.size, p);
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    EXPECT_EQ(cal->camera.dist.size(), 8u);
}

TEST(CameraCalibration, NamesAndLeavesOutAnOutlierView) {
    Scene s = makeScene(10, 40.0, 0.1, 3);
    std::mt19937 rng(7);
    std::normal_distribution<float> noise(0.0f, 4.0f);
    for (cv::Point2f& p : s.views[4].corners)
        p += cv::Point2f(noise(rng), noise(rng));
    auto cal = calibrateCamera(s.views, kBoard, s.truth.size);
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    EXPECT_FALSE(cal->views[4].used);
    EXPECT_NE(cal->views[4].note.find("outlier"), std::string::npos);
    EXPECT_GT(cal->views[4].rmsPx, 3.0);
    EXPECT_EQ(cal->used.size(), 9u);
    EXPECT_LT(cal->rmsPx, 0.15);
}

TEST(CameraCalibration, RefusesTooFewViews) {
    const Scene s = makeScene(2, 40.0, 0.1, 4);
    auto cal = calibrateCamera(s.views, kBoard, s.truth.size);
    ASSERT_FALSE(cal.ok());
    EXPECT_EQ(cal.error().kind, ErrorKind::BadInput);
    EXPECT_NE(cal.error().message.find("at least 3"), std::string::npos);
}

TEST(CameraCalibration, RefusesViewsOfAnotherSize) {
    Scene s = makeScene(5, 40.0, 0.1, 5);
    s.views[2].imageSize = {640, 480};
    auto cal = calibrateCamera(s.views, kBoard, s.truth.size);
    ASSERT_FALSE(cal.ok());
    EXPECT_EQ(cal.error().kind, ErrorKind::BadInput);
    EXPECT_EQ(cal.error().message.rfind("v2: image size 640x480", 0), 0u) << cal.error().message;
}

TEST(CameraCalibration, RefusesParallelBoards) {
    // Boards that only move and turn in their own plane: the focal length is not determined.
    const Scene s = makeScene(8, 0.0, 0.1, 6);
    ASSERT_EQ(s.views.size(), 8u);
    auto cal = calibrateCamera(s.views, kBoard, s.truth.size);
    ASSERT_FALSE(cal.ok());
    EXPECT_EQ(cal.error().kind, ErrorKind::BadInput);
    EXPECT_NE(cal.error().message.find("degenerate poses"), std::string::npos)
        << cal.error().message;
    EXPECT_NE(cal.error().message.find("v0"), std::string::npos);
}

TEST(CameraCalibration, RefusesAViewWithMissingCorners) {
    Scene s = makeScene(5, 40.0, 0.1, 8);
    s.views[1].corners.pop_back();
    auto cal = calibrateCamera(s.views, kBoard, s.truth.size);
    ASSERT_FALSE(cal.ok());
    EXPECT_EQ(cal.error().message.rfind("v1: 62 corners", 0), 0u) << cal.error().message;
}

} // namespace
} // namespace vl::calibration
