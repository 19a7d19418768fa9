// camera_model.cpp - forward distortion written out (it runs per point in hot loops, where
// cv::projectPoints' per-call overhead dominates); the 14-term tilted model goes through OpenCV.
#include "pipeline/geometry/camera_model.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

namespace vl::geometry {

namespace {
double coeff(const std::vector<double>& d, size_t i) {
    return i < d.size() ? d[i] : 0.0;
}
} // namespace

bool CameraModel::isValid() const {
    const size_t n = dist.size();
    const bool distOk = n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
    return distOk && size.width > 0 && size.height > 0 && K(0, 0) > 0 && K(1, 1) > 0 &&
           K(2, 2) == 1.0;
}

cv::Point2d CameraModel::distortNormalized(cv::Point2d xy) const {
    if (dist.empty())
        return xy;
    if (dist.size() == 14) {
        std::vector<cv::Point3d> obj{{xy.x, xy.y, 1.0}};
        std::vector<cv::Point2d> img;
        cv::projectPoints(obj, cv::Vec3d(), cv::Vec3d(), cv::Matx33d::eye(), dist, img);
        return img[0];
    }
    const double x = xy.x, y = xy.y;
    const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const double k1 = coeff(dist, 0), k2 = coeff(dist, 1), p1 = coeff(dist, 2), p2 = coeff(dist, 3),
                 k3 = coeff(dist, 4), k4 = coeff(dist, 5), k5 = coeff(dist, 6), k6 = coeff(dist, 7),
                 s1 = coeff(dist, 8), s2 = coeff(dist, 9), s3 = coeff(dist, 10),
                 s4 = coeff(dist, 11);
    const double radial = (1 + k1 * r2 + k2 * r4 + k3 * r6) / (1 + k4 * r2 + k5 * r4 + k6 * r6);
    const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x) + s1 * r2 + s2 * r4;
    const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y + s3 * r2 + s4 * r4;
    return {xd, yd};
}

cv::Point2d CameraModel::project(const cv::Vec3d& p) const {
    const cv::Point2d d = distortNormalized({p[0] / p[2], p[1] / p[2]});
    return {K(0, 0) * d.x + K(0, 1) * d.y + K(0, 2), K(1, 1) * d.y + K(1, 2)};
}

cv::Point2d CameraModel::undistort(cv::Point2d pixel) const {
    std::vector<cv::Point2d> in{pixel}, out;
    cv::undistortPoints(
        in, out, K, dist, cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
    return out[0];
}

void CameraModel::undistort(std::span<const cv::Point2f> pixels,
                            std::vector<cv::Point2f>& normalized) const {
    normalized.resize(pixels.size());
    if (pixels.empty())
        return;
    const cv::Mat in(static_cast<int>(pixels.size()), 1, CV_32FC2,
                     const_cast<cv::Point2f*>(pixels.data())); // NOLINT: read-only view
    cv::Mat out(static_cast<int>(normalized.size()), 1, CV_32FC2, normalized.data());
    cv::undistortPoints(
        in, out, K, dist, cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-9));
}

cv::Vec3d CameraModel::ray(cv::Point2d pixel) const {
    const cv::Point2d n = undistort(pixel);
    return cv::normalize(cv::Vec3d(n.x, n.y, 1.0));
}

} // namespace vl::geometry
