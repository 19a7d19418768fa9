// plane_warp.h - the left camera's view mapped to the projector through a plane at the working
// distance: the 2D overlay mode, which stays as the fallback when stereo fails.
//
// For each projector pixel the ray from the projector is cut with the plane z = d of the left
// camera frame and the point projected into the left camera (both through their distortion).
// The result is a remap table (projector pixel -> left pixel) built once per calibration;
// each frame is then a single cv::remap of the vein mask.
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"

namespace vl::render {

struct PlaneWarp {
    cv::Mat map1, map2; // for cv::remap, projector size, into left-camera pixels / sourceScale
    cv::Size projectorSize;
    double sourceScale = 1.0; // the source image is the left view scaled by this
};

// `sourceScale` lets the warp read a downscaled left image (0.5 = half resolution).
Expected<PlaneWarp> buildPlaneWarp(const geometry::Rig& rig, double workingDistanceMm,
                                   double sourceScale = 1.0);

// Draws `mask` (CV_8UC1 in the warp's source resolution, 255 = vein) into the projector frame
// `out` (CV_8UC3, projector size) in `colour`, black elsewhere; anti-aliased by the bilinear
// remap. `scratch` is a CV_8UC1 projector-size buffer kept between calls.
void drawWarped(const PlaneWarp& warp, const cv::Mat& mask, const cv::Scalar& colour,
                cv::Mat& scratch, cv::Mat& out);

} // namespace vl::render
