// camera_model.h - a pinhole camera (or projector) with OpenCV's lens distortion model.
#pragma once

#include <span>
#include <vector>

#include <opencv2/core.hpp>

namespace vl::geometry {

// Intrinsics of one camera or of the projector, in OpenCV's conventions: pixel (0,0) is the
// centre of the top-left pixel, z looks forward, distortion in OpenCV order
// (k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tx ty]]]]), 0, 4, 5, 8, 12 or 14 coefficients.
struct CameraModel {
    cv::Matx33d K = cv::Matx33d::eye();
    std::vector<double> dist;
    cv::Size size;

    [[nodiscard]] double fx() const { return K(0, 0); }
    [[nodiscard]] double fy() const { return K(1, 1); }
    [[nodiscard]] cv::Point2d principalPoint() const { return {K(0, 2), K(1, 2)}; }

    // Normalised image coordinates (x/z, y/z) -> distorted normalised coordinates.
    [[nodiscard]] cv::Point2d distortNormalized(cv::Point2d xy) const;
    // A point in this camera's frame (mm) -> pixel, through the distortion.
    [[nodiscard]] cv::Point2d project(const cv::Vec3d& pointInCamera) const;
    // A pixel -> undistorted normalised coordinates (the ray is (x, y, 1)); iterative, exact to
    // about 1e-9 for the distortion of real lenses.
    [[nodiscard]] cv::Point2d undistort(cv::Point2d pixel) const;
    void undistort(std::span<const cv::Point2f> pixels, std::vector<cv::Point2f>& normalized) const;
    // A pixel -> unit ray direction in this camera's frame.
    [[nodiscard]] cv::Vec3d ray(cv::Point2d pixel) const;

    [[nodiscard]] bool contains(cv::Point2d pixel, double margin = 0.0) const {
        return pixel.x >= -0.5 + margin && pixel.y >= -0.5 + margin &&
               pixel.x < size.width - 0.5 - margin && pixel.y < size.height - 0.5 - margin;
    }
    [[nodiscard]] bool isValid() const;
};

} // namespace vl::geometry
