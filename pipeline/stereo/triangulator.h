// triangulator.h - a 3D point from a matched pair (IAS paper, Eq. 5-6), then refined.
//
// Linear first: the DLT of Eq. 6 with P1 = [I | 0] and P2 = [R | T] on undistorted normalised
// coordinates (the K of Eq. 5 divided out, which conditions the 4x4 system), solved as the
// smallest eigenvector of A^T A. Then Gauss-Newton on the reprojection error in pixels of both
// views through the full lens model, which is what the DLT's algebraic error only
// approximates (it weighs the two views by their depth and ignores distortion's scale).
// Const, allocation-free: one triangulator may serve several threads.
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/stereo/stereo_geometry.h"

namespace vl::stereo {

struct Triangulation {
    cv::Vec3d point;        // left camera frame, mm
    double leftErrorPx = 0; // reprojection error in each view after refinement
    double rightErrorPx = 0;
    bool valid = false; // in front of both cameras
};

class Triangulator {
public:
    explicit Triangulator(const StereoGeometry& geometry, int iterations = 3)
        : geometry_(&geometry)
        , iterations_(iterations) {}

    // The DLT alone, on undistorted normalised coordinates of each view.
    [[nodiscard]] cv::Vec3d linear(cv::Point2d leftNormalized, cv::Point2d rightNormalized) const;
    // DLT, then Gauss-Newton on the pixel reprojection errors.
    [[nodiscard]] Triangulation triangulate(cv::Point2d leftNormalized, cv::Point2d rightNormalized,
                                            cv::Point2d leftPixel, cv::Point2d rightPixel) const;
    // Pixel of a left-frame point in a view.
    [[nodiscard]] cv::Point2d project(Side side, const cv::Vec3d& pointLeft) const;

private:
    const StereoGeometry* geometry_;
    int iterations_;
};

} // namespace vl::stereo
