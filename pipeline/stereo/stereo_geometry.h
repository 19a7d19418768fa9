// stereo_geometry.h - the calibrated pair as the matcher sees it: undistortion of pixels, and a
// rectified frame in which epipolar lines are horizontal.
//
// The rectified frame is a rotation of the left camera frame whose x axis is the baseline (the
// left camera centre to the right one) and whose z axis is the mean of the two optical axes.
// Both cameras, rotated into it, become one pinhole of focal length focal() at two centres
// baseline() apart along x, so corresponding points have the same rectified y and differ in x
// by the disparity focal() * baseline() / Z. Only points are rectified (no image is resampled):
// a pixel is undistorted exactly (Newton on the lens model), turned into a ray, rotated and
// projected - "rectified pixels" keep the scale of the input pixels.
//
// Built once per calibration; every query is const, allocation-free and thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/geometry/rig.h"

namespace vl::stereo {

enum class Side { Left, Right };

class StereoGeometry {
public:
    StereoGeometry() = default;
    explicit StereoGeometry(const geometry::Rig& rig);

    [[nodiscard]] const geometry::Rig& rig() const { return rig_; }
    [[nodiscard]] const geometry::CameraModel& camera(Side s) const {
        return s == Side::Left ? rig_.left : rig_.right;
    }
    [[nodiscard]] double focal() const { return focal_; }
    [[nodiscard]] double baseline() const { return baseline_; }
    // Camera-frame vector -> rectified-frame vector.
    [[nodiscard]] const cv::Matx33d& toRectified(Side s) const {
        return s == Side::Left ? leftToRect_ : rightToRect_;
    }

    // Pixel -> undistorted normalised coordinates (the ray is (x, y, 1)).
    [[nodiscard]] cv::Point2d normalize(Side s, cv::Point2d pixel) const;
    // Pixel -> rectified pixel (and the normalised coordinates on the way, if asked).
    [[nodiscard]] cv::Point2d rectify(Side s, cv::Point2d pixel,
                                      cv::Point2d* normalized = nullptr) const;
    // Rectified pixel -> undistorted normalised coordinates of that camera.
    [[nodiscard]] cv::Point2d unrectify(Side s, cv::Point2d rectified) const;
    // Rectified pixel -> pixel of that camera (through its distortion).
    [[nodiscard]] cv::Point2d rectifiedToPixel(Side s, cv::Point2d rectified) const;
    // A point in the left camera frame -> rectified pixel of a view; false behind it.
    bool projectRectified(Side s, const cv::Vec3d& pointLeft, cv::Point2d& rectified) const;
    // The left-frame point seen at rectified left pixel `r` with disparity `d` (> 0).
    [[nodiscard]] cv::Vec3d pointFromDisparity(cv::Point2d r, double d) const;
    // Rectified depth (Z in the rectified frame) of a left-frame point.
    [[nodiscard]] double rectifiedDepth(const cv::Vec3d& pointLeft) const {
        return leftToRect_(2, 0) * pointLeft[0] + leftToRect_(2, 1) * pointLeft[1] +
               leftToRect_(2, 2) * pointLeft[2];
    }
    // The point where the two optical axes pass closest (the rig's convergence point), in the
    // left frame; z <= 0 when they do not converge in front of the rig.
    [[nodiscard]] cv::Vec3d convergencePoint() const { return convergence_; }

private:
    geometry::Rig rig_;
    cv::Matx33d leftToRect_ = cv::Matx33d::eye(), rightToRect_ = cv::Matx33d::eye();
    cv::Matx33d rectToLeft_ = cv::Matx33d::eye(), rectToRight_ = cv::Matx33d::eye();
    double focal_ = 1.0, baseline_ = 1.0;
    cv::Vec3d convergence_{0, 0, 0};
};

// Undistorted normalised coordinates of a pixel: Newton iterations on the camera's forward
// model (exact to ~1e-12; no allocation for every model but the 14-term tilted one).
[[nodiscard]] cv::Point2d undistortPixel(const geometry::CameraModel& camera, cv::Point2d pixel);

} // namespace vl::stereo
