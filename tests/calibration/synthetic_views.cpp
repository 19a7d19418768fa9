// synthetic_views.cpp
#include "tests/calibration/synthetic_views.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

namespace vl::test {

geometry::CameraModel syntheticCamera(cv::Size size, double f, std::vector<double> dist) {
    geometry::CameraModel cam;
    cam.size = size;
    cam.K =
        cv::Matx33d(f, 0, size.width / 2.0 + 7.3, 0, f * 1.0005, size.height / 2.0 - 5.1, 0, 0, 1);
    cam.dist = std::move(dist);
    return cam;
}

std::vector<geometry::RigidTransform> boardPoses(const geometry::CameraModel& cam,
                                                 const calibration::Chessboard& board,
                                                 double distanceMm, double maxTiltDeg, int count,
                                                 std::mt19937& rng) {
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const std::vector<cv::Point3f> object = board.objectPoints();
    const cv::Vec3d centre((board.cols - 1) * board.squareMm / 2.0,
                           (board.rows - 1) * board.squareMm / 2.0, 0.0);
    std::vector<geometry::RigidTransform> poses;
    for (int attempt = 0; attempt < 10000 && static_cast<int>(poses.size()) < count; ++attempt) {
        const double tilt = maxTiltDeg * CV_PI / 180.0 * std::sqrt(std::abs(unit(rng)));
        const double axisAngle = CV_PI * unit(rng);
        const double spin = 20.0 * CV_PI / 180.0 * unit(rng);
        cv::Matx33d Rtilt, Rspin;
        cv::Rodrigues(cv::Vec3d(std::cos(axisAngle), std::sin(axisAngle), 0) * tilt, Rtilt);
        cv::Rodrigues(cv::Vec3d(0, 0, spin), Rspin);
        const cv::Matx33d R = Rtilt * Rspin;
        const double z = distanceMm * (1.0 + 0.15 * unit(rng));
        const cv::Vec3d target(0.08 * z * unit(rng), 0.06 * z * unit(rng), z);
        geometry::RigidTransform pose{R, target - R * centre};
        bool inside = true;
        for (const cv::Point3f& p : object) {
            const cv::Vec3d x = pose.apply(cv::Vec3d(p.x, p.y, p.z));
            if (x[2] <= 0 || !cam.contains(cam.project(x), 20.0)) {
                inside = false;
                break;
            }
        }
        if (inside)
            poses.push_back(pose);
    }
    return poses;
}

calibration::BoardView projectBoard(const geometry::CameraModel& cam,
                                    const geometry::RigidTransform& pose,
                                    const calibration::Chessboard& board, double sigmaPx,
                                    std::mt19937& rng, std::string name) {
    std::normal_distribution<double> noise(0.0, sigmaPx);
    calibration::BoardView v;
    v.name = std::move(name);
    v.imageSize = cam.size;
    for (const cv::Point3f& p : board.objectPoints()) {
        const cv::Point2d q = cam.project(pose.apply(cv::Vec3d(p.x, p.y, p.z)));
        v.corners.emplace_back(static_cast<float>(q.x + (sigmaPx > 0 ? noise(rng) : 0.0)),
                               static_cast<float>(q.y + (sigmaPx > 0 ? noise(rng) : 0.0)));
    }
    return v;
}

double rotationErrorDeg(const cv::Matx33d& a, const cv::Matx33d& b) {
    const cv::Matx33d d = a * b.t();
    return std::acos(std::clamp((cv::trace(d) - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / CV_PI;
}

} // namespace vl::test
