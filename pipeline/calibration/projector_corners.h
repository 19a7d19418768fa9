// projector_corners.h - where the board's corners are in the projector's image, from the
// decoded Gray codes around each corner (Moreno & Taubin 2012, "local homographies").
//
// The decoded projector coordinates of the camera pixels in a window around a corner are fitted
// with a homography camera -> projector (exact for a plane seen through two pinholes, and a good
// local model when lens distortion is smooth over the window); the corner's sub-pixel camera
// position mapped through it is the corner in the projector. Outliers among the decoded pixels
// (wrong codes at stripe boundaries or in the black squares' weak light) are removed by RANSAC
// before the least-squares fit.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/structured_light/decoded_view.h"

namespace vl::calibration {

struct ProjectorCornerParams {
    // Half the side of the window around a corner, camera pixels. 0 = half the smallest corner
    // spacing in the image (the window then covers about one square), clamped to [minHalf, 40].
    int halfWindowPx = 0;
    int minHalfWindowPx = 6;
    // A corner needs decoded pixels over at least this share of its window.
    double minDecodedShare = 0.25;
    // RANSAC inlier threshold, projector pixels.
    double ransacThresholdPx = 2.0;
    // Use only the pixels whose both coordinates came from stripe-boundary crossings (sub-stripe
    // precise), when there are enough of them.
    bool preferPrecise = true;
};

struct ProjectorCorner {
    std::optional<cv::Point2f> projector; // nothing when the corner could not be decoded
    int samples = 0;                      // decoded pixels used (inliers)
    double residualPx = 0; // RMS of the homography's inlier residuals, projector pixels
};

// One result per camera corner, in order.
std::vector<ProjectorCorner> findProjectorCorners(const structured_light::DecodedView& decoded,
                                                  std::span<const cv::Point2f> cameraCorners,
                                                  double minCornerSpacingPx,
                                                  const ProjectorCornerParams& params = {});

} // namespace vl::calibration
