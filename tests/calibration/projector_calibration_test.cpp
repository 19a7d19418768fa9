// The projector through the camera, from synthetic corners with an exact truth, and the
// local-homography corner finder on a synthetic decoded view.
#include <gtest/gtest.h>

#include "pipeline/calibration/projector_calibration.h"
#include "pipeline/calibration/projector_corners.h"
#include "tests/calibration/synthetic_views.h"

namespace vl::calibration {
namespace {

const Chessboard kBoard{9, 7, 20.0};

struct ProcamScene {
    geometry::CameraModel camera, projector;
    geometry::RigidTransform cameraToProjector;
    std::vector<ProjectorView> views;
};

ProcamScene makeScene(int count, unsigned seed, double sigmaCam, double sigmaProj) {
    std::mt19937 rng(seed);
    ProcamScene s;
    s.camera = test::syntheticCamera({1280, 1024}, 1400.0, {-0.1, 0.05, 0.0, 0.0, 0.0});
    s.projector.size = {1280, 720};
    // A projector with its principal point near the bottom edge (lens shift), as most have.
    s.projector.K = cv::Matx33d(1500.0, 0, 650.0, 0, 1500.0, 700.0, 0, 0, 1);
    s.projector.dist = {0.02, -0.01, 0.0, 0.0, 0.0};
    // 40 mm right of and 45 mm above the camera, aimed so that the point 350 mm ahead of the
    // camera lands at the centre of the projector's image (12.8 degrees above its axis).
    const cv::Vec3d centre(40.0, -45.0, 0.0), aim(0.0, 79.5, 350.0);
    const cv::Vec3d z = cv::normalize(aim - centre);
    const cv::Vec3d x = cv::normalize(cv::Vec3d(0, 1, 0).cross(z));
    const cv::Vec3d y = z.cross(x);
    const cv::Matx33d R(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
    s.cameraToProjector = {R, -(R * centre)};
    const auto poses = test::boardPoses(s.camera, kBoard, 350.0, 35.0, 40 * count, rng);
    for (const auto& pose : poses) {
        if (static_cast<int>(s.views.size()) == count)
            break;
        const geometry::RigidTransform inProjector = s.cameraToProjector.after(pose);
        const calibration::BoardView proj =
            test::projectBoard(s.projector, inProjector, kBoard, sigmaProj, rng, "p");
        bool inside = true;
        for (const cv::Point2f& p : proj.corners)
            inside = inside && s.projector.contains(p, 10.0);
        if (!inside)
            continue;
        ProjectorView v;
        v.name = "pose_" + std::to_string(s.views.size());
        v.cameraCorners = test::projectBoard(s.camera, pose, kBoard, sigmaCam, rng, v.name).corners;
        for (const cv::Point2f& p : proj.corners)
            v.projectorCorners.emplace_back(p);
        s.views.push_back(std::move(v));
    }
    return s;
}

TEST(ProjectorCalibration, RecoversProjectorAndPose) {
    const ProcamScene s = makeScene(8, 21, 0.1, 0.15);
    ASSERT_EQ(s.views.size(), 8u);
    auto cal = calibrateProjector(s.camera, s.projector.size, kBoard, s.views);
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    EXPECT_EQ(cal->viewsUsed, 8);
    EXPECT_NEAR(cal->projector.fx(), s.projector.fx(), 0.003 * s.projector.fx());
    EXPECT_NEAR(cal->projector.fy(), s.projector.fy(), 0.003 * s.projector.fy());
    EXPECT_NEAR(cal->projector.K(0, 2), s.projector.K(0, 2), 3.0);
    EXPECT_NEAR(cal->projector.K(1, 2), s.projector.K(1, 2), 3.0);
    EXPECT_LT(test::rotationErrorDeg(cal->leftToProjector.R, s.cameraToProjector.R), 0.1);
    EXPECT_LT(cv::norm(cal->leftToProjector.t - s.cameraToProjector.t), 0.5);
    // 0.15 px of noise per axis: a 2D error of about 0.18 px median.
    EXPECT_LT(cal->projectorErrors.median, 0.3);
    EXPECT_TRUE(cal->lm.converged);
}

TEST(ProjectorCalibration, LeavesOutADecodingError) {
    ProcamScene s = makeScene(6, 22, 0.1, 0.1);
    ASSERT_EQ(s.views.size(), 6u);
    *s.views[2].projectorCorners[30] += cv::Point2f(6.0f, -4.0f);
    auto cal = calibrateProjector(s.camera, s.projector.size, kBoard, s.views);
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    EXPECT_EQ(cal->cornersLeftOut, 1);
    EXPECT_LT(cal->projectorErrors.max, 1.0);
}

TEST(ProjectorCalibration, NeedsThreePosesWithDecodedCorners) {
    ProcamScene s = makeScene(3, 23, 0.1, 0.1);
    ASSERT_EQ(s.views.size(), 3u);
    for (auto& c : s.views[1].projectorCorners)
        c.reset();
    auto cal = calibrateProjector(s.camera, s.projector.size, kBoard, s.views);
    ASSERT_FALSE(cal.ok());
    EXPECT_EQ(cal.error().kind, ErrorKind::BadInput);
    EXPECT_NE(cal.error().message.find("at least 3"), std::string::npos) << cal.error().message;
}

TEST(ProjectorCorners, MapsCornersThroughTheLocalHomography) {
    // A decoded view where the projector coordinate is an exact homography of the camera pixel.
    const cv::Matx33d H(0.9, 0.05, 30.0, -0.03, 1.1, 12.0, 1e-5, 2e-5, 1.0);
    structured_light::DecodedView d;
    const cv::Size size(320, 240);
    d.u.create(size, CV_32F);
    d.v.create(size, CV_32F);
    d.flags.create(size, CV_8U);
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
            const cv::Vec3d q = H * cv::Vec3d(x, y, 1);
            d.u.at<float>(y, x) = static_cast<float>(q[0] / q[2]);
            d.v.at<float>(y, x) = static_cast<float>(q[1] / q[2]);
            d.flags.at<uint8_t>(y, x) = structured_light::DecodedView::kDecoded |
                                        structured_light::DecodedView::kUPrecise |
                                        structured_light::DecodedView::kVPrecise;
        }
    // A few wrong codes near the first corner.
    for (int k = 0; k < 6; ++k)
        d.u.at<float>(100 + k, 100) += 40.0f;
    const std::vector<cv::Point2f> corners{{100.3f, 102.7f}, {200.5f, 150.25f}, {5.0f, 5.0f}};
    const auto out = findProjectorCorners(d, corners, 30.0);
    ASSERT_EQ(out.size(), 3u);
    for (size_t i = 0; i < 2; ++i) {
        ASSERT_TRUE(out[i].projector.has_value());
        const cv::Vec3d q = H * cv::Vec3d(corners[i].x, corners[i].y, 1);
        EXPECT_NEAR(out[i].projector->x, q[0] / q[2], 1e-3);
        EXPECT_NEAR(out[i].projector->y, q[1] / q[2], 1e-3);
    }
    // At the image's corner only a quarter of the window exists: still enough here.
    EXPECT_TRUE(out[2].projector.has_value());
    // Nothing decoded: no corner.
    d.flags.setTo(0);
    EXPECT_FALSE(findProjectorCorners(d, corners, 30.0)[0].projector.has_value());
}

} // namespace
} // namespace vl::calibration
