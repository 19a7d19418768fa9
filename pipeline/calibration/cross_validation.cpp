// cross_validation.cpp
#include "pipeline/calibration/cross_validation.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

namespace vl::calibration {

Expected<HeldOutError> heldOutError(std::span<const BoardView> views, const Chessboard& board,
                                    cv::Size imageSize, DistortionModel model) {
    if (views.size() < 4)
        return Error::badInput("held-out error needs at least 4 views, got " +
                               std::to_string(views.size()));
    const std::vector<cv::Point3f> object = board.objectPoints();
    const auto calibrate = [&](std::span<const BoardView> use, cv::Mat& K,
                               cv::Mat& dist) -> double {
        std::vector<std::vector<cv::Point3f>> objectPoints(use.size(), object);
        std::vector<std::vector<cv::Point2f>> imagePoints;
        for (const BoardView& v : use)
            imagePoints.push_back(v.corners);
        std::vector<cv::Mat> rvecs, tvecs;
        return cv::calibrateCamera(objectPoints, imagePoints, imageSize, K, dist, rvecs, tvecs,
                                   modelFlags(model));
    };
    HeldOutError out;
    try {
        cv::Mat K, dist;
        out.fitRmsPx = calibrate(views, K, dist);
        double sum2 = 0.0;
        size_t n = 0;
        for (size_t i = 0; i < views.size(); ++i) {
            std::vector<BoardView> rest;
            for (size_t j = 0; j < views.size(); ++j)
                if (j != i)
                    rest.push_back(views[j]);
            calibrate(rest, K, dist);
            cv::Vec3d rvec, tvec;
            cv::solvePnP(object, views[i].corners, K, dist, rvec, tvec);
            std::vector<cv::Point2f> projected;
            cv::projectPoints(object, rvec, tvec, K, dist, projected);
            for (size_t k = 0; k < projected.size(); ++k) {
                const cv::Point2f d = projected[k] - views[i].corners[k];
                sum2 += d.x * d.x + d.y * d.y;
                ++n;
            }
        }
        out.heldOutRmsPx = std::sqrt(sum2 / static_cast<double>(n));
    } catch (const cv::Exception& e) {
        return Error::badInput("held-out error: calibration failed: " + e.err);
    }
    return out;
}

} // namespace vl::calibration
