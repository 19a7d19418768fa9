// Real projector captures: ../shared/data/procam_graycode_kamino410, 3 poses of a 9x7 board
// (square 75) under OpenCV-ordered Gray codes of a 1024x768 projector, and the author's own
// calibration from 5 poses (calibration_result.xml, stereo RMS 0.8566). Our figures from the 3
// poses are printed beside the author's; the assertions bound them loosely, because 3 poses
// determine a camera and a projector far less well than 5. The author's projector intrinsics turn
// out not to describe these three captures at all (see AuthorsCalibrationAgainstOurDecodedCorners).
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/calibration/camera_calibration.h"
#include "pipeline/calibration/corner_detector.h"
#include "pipeline/calibration/projector_calibration.h"
#include "pipeline/calibration/projector_corners.h"
#include "pipeline/structured_light/gray_code_decoder.h"
#include "pipeline/structured_light/opencv_gray_code.h"
#include "tests/support/test_support.h"

namespace vl::calibration {
namespace {

namespace fs = std::filesystem;
const Chessboard kBoard{9, 7, 75.0};
const cv::Size kProjector{1024, 768};

struct Capture {
    BoardView board;
    ProjectorView projector;
    std::vector<ProjectorCorner> corners;
};

std::vector<Capture> loadCaptures(const fs::path& dir) {
    const auto scheme = structured_light::OpenCvGrayCode::forProjector(kProjector);
    structured_light::GrayCodeDecoder decoder(scheme.columns, scheme.rows, {});
    std::vector<Capture> out;
    for (int c = 0; c < 3; ++c) {
        const fs::path capture = dir / ("capture_" + std::to_string(c));
        std::vector<cv::Mat> images;
        for (int i = 0; i < scheme.patternCount(); ++i) {
            char name[32];
            std::snprintf(name, sizeof name, "graycode_%02d.png", i);
            images.push_back(cv::imread((capture / name).string(), cv::IMREAD_GRAYSCALE));
            EXPECT_FALSE(images.back().empty()) << capture / name;
        }
        const cv::Mat& white = images[static_cast<size_t>(scheme.patternCount() - 2)];
        auto corners = detectChessboard(white, kBoard);
        EXPECT_TRUE(corners.has_value()) << capture;
        if (!corners)
            continue;
        auto ordered = scheme.toLayoutOrder(images);
        EXPECT_TRUE(ordered.ok());
        structured_light::DecodedView decoded;
        EXPECT_TRUE(decoder.decode(*ordered, decoded).ok());
        Capture cap;
        cap.board = {capture.filename().string(), corners->corners, white.size()};
        cap.corners = findProjectorCorners(decoded, corners->corners, corners->minSpacingPx);
        cap.projector.name = cap.board.name;
        cap.projector.cameraCorners = corners->corners;
        for (const ProjectorCorner& pc : cap.corners)
            cap.projector.projectorCorners.push_back(pc.projector);
        out.push_back(std::move(cap));
    }
    return out;
}

struct Author {
    cv::Matx33d camK, projK;
    std::vector<double> camDist, projDist;
    geometry::RigidTransform camToProj;
    double rms = 0;
};

Author readAuthor(const fs::path& file) {
    cv::FileStorage fs(file.string(), cv::FileStorage::READ);
    Author a;
    cv::Mat m;
    fs["cam_int"] >> m;
    a.camK = cv::Matx33d(m);
    fs["proj_int"] >> m;
    a.projK = cv::Matx33d(m);
    fs["cam_dist"] >> m;
    a.camDist.assign(m.begin<double>(), m.end<double>());
    fs["proj_dist"] >> m;
    a.projDist.assign(m.begin<double>(), m.end<double>());
    fs["rms"] >> a.rms;
    fs["roration"] >> m; // sic
    a.camToProj.R = cv::Matx33d(m);
    fs["translation"] >> m;
    a.camToProj.t = cv::Vec3d(m.at<double>(0), m.at<double>(1), m.at<double>(2));
    return a;
}

// RMS over the camera's and the projector's points together: what stereoCalibrate reports.
double jointRms(const ProjectorCalibration& p) {
    const double n = p.cameraErrors.count + p.projectorErrors.count;
    return std::sqrt((p.cameraErrors.rms * p.cameraErrors.rms * p.cameraErrors.count +
                      p.projectorErrors.rms * p.projectorErrors.rms * p.projectorErrors.count) /
                     n);
}

void printIntrinsics(const char* what, const cv::Matx33d& ours, const cv::Matx33d& theirs) {
    std::printf("  %-9s ours fx %8.1f fy %8.1f cx %7.1f cy %7.1f | author fx %8.1f fy %8.1f cx "
                "%7.1f cy %7.1f | diff fx %+.2f %% fy %+.2f %% cx %+.1f cy %+.1f px\n",
                what, ours(0, 0), ours(1, 1), ours(0, 2), ours(1, 2), theirs(0, 0), theirs(1, 1),
                theirs(0, 2), theirs(1, 2), 100.0 * (ours(0, 0) / theirs(0, 0) - 1.0),
                100.0 * (ours(1, 1) / theirs(1, 1) - 1.0), ours(0, 2) - theirs(0, 2),
                ours(1, 2) - theirs(1, 2));
}

TEST(Kamino410, ProjectorFromThreePoses) {
    VL_REQUIRE_DATA(dir, "procam_graycode_kamino410");
    const std::vector<Capture> captures = loadCaptures(dir);
    ASSERT_EQ(captures.size(), 3u);
    const Author author = readAuthor(dir / "calibration_result.xml");
    for (const Capture& c : captures) {
        int decoded = 0;
        double residual = 0;
        for (const ProjectorCorner& pc : c.corners)
            if (pc.projector) {
                ++decoded;
                residual += pc.residualPx;
            }
        std::printf("%s: %d of %d corners decoded, mean local-homography residual %.3f px\n",
                    c.board.name.c_str(), decoded, kBoard.cornerCount(),
                    decoded ? residual / decoded : 0.0);
        EXPECT_GE(decoded, 50);
    }

    // The camera from its 3 views (the author used 5).
    std::vector<BoardView> boards;
    std::vector<ProjectorView> views;
    for (const Capture& c : captures) {
        boards.push_back(c.board);
        views.push_back(c.projector);
    }
    auto cam = calibrateCamera(boards, kBoard, {1280, 1024});
    ASSERT_TRUE(cam.ok()) << cam.error().message;
    auto proj = calibrateProjector(cam->camera, kProjector, kBoard, views);
    ASSERT_TRUE(proj.ok()) << proj.error().message;
    std::printf("kamino410, 3 poses: camera rms %.4f px; projector rms %.4f px (median %.4f), "
                "joint rms %.4f px (author, 5 poses: %.4f); Zhang-only projector rms %.4f px; "
                "corners used %d, left out %d\n",
                cam->rmsPx, proj->projectorRmsPx, proj->projectorErrors.median, jointRms(*proj),
                author.rms, proj->initialRmsPx, proj->cornersUsed, proj->cornersLeftOut);
    printIntrinsics("camera", cam->camera.K, author.camK);
    printIntrinsics("projector", proj->projector.K, author.projK);
    std::printf("  projector fx, fy, cx, cy standard deviations: %.1f %.1f %.1f %.1f px\n",
                proj->projectorStd[0], proj->projectorStd[1], proj->projectorStd[2],
                proj->projectorStd[3]);
    std::printf("  camera -> projector: ours t (%.1f, %.1f, %.1f) mm, author t (%.1f, %.1f, %.1f) "
                "mm\n",
                proj->leftToProjector.t[0], proj->leftToProjector.t[1], proj->leftToProjector.t[2],
                author.camToProj.t[0], author.camToProj.t[1], author.camToProj.t[2]);
    EXPECT_LT(jointRms(*proj), 1.0);
    EXPECT_LT(proj->projectorErrors.median, 1.0);
    // The camera agrees with the author's within 1 % in focal length. The projector does not
    // (ours is about half the author's), and AuthorsCalibrationAgainstOurDecodedCorners shows
    // why we keep ours: the author's intrinsics do not reproduce these three captures.
    EXPECT_NEAR(cam->camera.fx(), author.camK(0, 0), 0.01 * author.camK(0, 0));
    EXPECT_LT(proj->projectorStd[0], 0.01 * proj->projector.fx());
}

// The author's calibration applied to the corners we decode: each board placed by the author's
// camera, projected with the author's projector and pose, against our projector coordinates.
TEST(Kamino410, AuthorsCalibrationAgainstOurDecodedCorners) {
    VL_REQUIRE_DATA(dir, "procam_graycode_kamino410");
    const std::vector<Capture> captures = loadCaptures(dir);
    const Author author = readAuthor(dir / "calibration_result.xml");
    const auto object = kBoard.objectPoints();
    double sum2 = 0;
    int n = 0;
    for (const Capture& c : captures) {
        cv::Vec3d rvec, tvec;
        cv::solvePnP(object, c.board.corners, author.camK, author.camDist, rvec, tvec);
        cv::Matx33d R;
        cv::Rodrigues(rvec, R);
        geometry::CameraModel proj;
        proj.K = author.projK;
        proj.dist = author.projDist;
        for (size_t k = 0; k < object.size(); ++k) {
            if (!c.projector.projectorCorners[k])
                continue;
            const cv::Vec3d X =
                author.camToProj.apply(R * cv::Vec3d(object[k].x, object[k].y, 0) + tvec);
            const cv::Point2d q = proj.project(X);
            sum2 += std::pow(q.x - c.projector.projectorCorners[k]->x, 2) +
                    std::pow(q.y - c.projector.projectorCorners[k]->y, 2);
            ++n;
        }
    }
    std::printf("kamino410: the author's calibration reprojects our decoded corners with RMS "
                "%.2f projector px\n",
                std::sqrt(sum2 / n));

    // The author's intrinsics with the pose camera -> projector refitted to these corners.
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> cam, prj;
    for (const Capture& c : captures) {
        obj.emplace_back();
        cam.emplace_back();
        prj.emplace_back();
        for (size_t k = 0; k < object.size(); ++k)
            if (c.projector.projectorCorners[k]) {
                obj.back().push_back(object[k]);
                cam.back().push_back(c.board.corners[k]);
                prj.back().push_back(*c.projector.projectorCorners[k]);
            }
    }
    cv::Mat K1(author.camK), D1(author.camDist, true), K2(author.projK), D2(author.projDist, true);
    cv::Mat R, T, E, F;
    const double refitted = cv::stereoCalibrate(obj, cam, prj, K1, D1, K2, D2, {1280, 1024}, R, T,
                                                E, F, cv::CALIB_FIX_INTRINSIC);
    std::printf("kamino410: the author's intrinsics with R, T refitted: stereo RMS %.2f px\n",
                refitted);

    // calibrate.py passes numpy shapes (height, width) where OpenCV expects (width, height);
    // the size only seeds the principal point, but from a wrong seed the fit may settle
    // elsewhere. The projector corners alone, from both seeds:
    for (const cv::Size seed : {kProjector, cv::Size(kProjector.height, kProjector.width)}) {
        cv::Mat K, D;
        std::vector<cv::Mat> rv, tv;
        const double r = cv::calibrateCamera(obj, prj, seed, K, D, rv, tv);
        std::printf("kamino410: projector alone, size seed %dx%d: rms %.3f px, fx %.1f fy %.1f "
                    "cx %.1f cy %.1f\n",
                    seed.width, seed.height, r, K.at<double>(0, 0), K.at<double>(1, 1),
                    K.at<double>(0, 2), K.at<double>(1, 2));
    }
}

// The projector part alone: through the author's camera intrinsics (from 5 poses) instead of
// ours from 3.
TEST(Kamino410, ProjectorThroughTheAuthorsCamera) {
    VL_REQUIRE_DATA(dir, "procam_graycode_kamino410");
    const std::vector<Capture> captures = loadCaptures(dir);
    ASSERT_EQ(captures.size(), 3u);
    const Author author = readAuthor(dir / "calibration_result.xml");
    geometry::CameraModel camera;
    camera.K = author.camK;
    camera.dist = author.camDist;
    camera.size = {1280, 1024};
    std::vector<ProjectorView> views;
    for (const Capture& c : captures)
        views.push_back(c.projector);
    auto proj = calibrateProjector(camera, kProjector, kBoard, views);
    ASSERT_TRUE(proj.ok()) << proj.error().message;
    std::printf("kamino410, 3 poses, author's camera: projector rms %.4f px (median %.4f), "
                "camera rms %.4f px, joint rms %.4f px\n",
                proj->projectorRmsPx, proj->projectorErrors.median, proj->cameraErrors.rms,
                jointRms(*proj));
    printIntrinsics("projector", proj->projector.K, author.projK);
    EXPECT_LT(jointRms(*proj), 1.0);
}

} // namespace
} // namespace vl::calibration
