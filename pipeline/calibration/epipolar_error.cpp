// epipolar_error.cpp
#include "pipeline/calibration/epipolar_error.h"

#include <cmath>

namespace vl::calibration {

namespace {

cv::Matx33d cross(const cv::Vec3d& t) {
    return {0, -t[2], t[1], t[2], 0, -t[0], -t[1], t[0], 0};
}

// Undistorted pixels of the ideal camera with the same K.
std::vector<cv::Point2d> idealPixels(const geometry::CameraModel& cam,
                                     std::span<const cv::Point2f> pixels) {
    std::vector<cv::Point2f> normalized;
    cam.undistort(pixels, normalized);
    std::vector<cv::Point2d> out;
    out.reserve(normalized.size());
    for (const cv::Point2f& n : normalized)
        out.emplace_back(cam.K(0, 0) * n.x + cam.K(0, 1) * n.y + cam.K(0, 2),
                         cam.K(1, 1) * n.y + cam.K(1, 2));
    return out;
}

double lineDistance(const cv::Vec3d& line, const cv::Point2d& p) {
    const double n = std::hypot(line[0], line[1]);
    return n > 0 ? std::abs(line[0] * p.x + line[1] * p.y + line[2]) / n : 0.0;
}

} // namespace

cv::Matx33d fundamentalMatrix(const geometry::CameraModel& a, const geometry::CameraModel& b,
                              const geometry::RigidTransform& aToB) {
    const cv::Matx33d E = cross(aToB.t) * aToB.R;
    return b.K.inv().t() * E * a.K.inv();
}

std::vector<double> epipolarDistances(const geometry::CameraModel& a,
                                      const geometry::CameraModel& b,
                                      const geometry::RigidTransform& aToB,
                                      std::span<const cv::Point2f> pa,
                                      std::span<const cv::Point2f> pb) {
    std::vector<double> out;
    if (pa.size() != pb.size() || pa.empty())
        return out;
    const cv::Matx33d F = fundamentalMatrix(a, b, aToB);
    const std::vector<cv::Point2d> ia = idealPixels(a, pa), ib = idealPixels(b, pb);
    out.reserve(pa.size());
    for (size_t i = 0; i < ia.size(); ++i) {
        const cv::Vec3d xa(ia[i].x, ia[i].y, 1.0), xb(ib[i].x, ib[i].y, 1.0);
        const cv::Vec3d lineInB = F * xa, lineInA = F.t() * xb;
        out.push_back(0.5 * (lineDistance(lineInB, ib[i]) + lineDistance(lineInA, ia[i])));
    }
    return out;
}

} // namespace vl::calibration
