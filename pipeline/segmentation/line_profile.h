// line_profile.h - a dark line's profile across a centreline point, read in the input image at
// full resolution: how sharp the line is (the test that tells a mark on the skin from a vein
// under it) and where its centre is (fitted with a sloping background).
//
// Sharpness.
// Light that reaches a vein has crossed at least a millimetre of scattering tissue on its way
// in and out, so a vein's shadow is blurred by that much whatever its size: at the device's
// 6-7 px/mm its profile takes several pixels to recover from its darkest point. Creases and
// hairs are on the surface: only the lens blurs them, and their profile recovers within a pixel
// or two. The working resolution of the segmentation (1/4) cannot see that difference, so the
// profile is read across the line in the input image, at full resolution.
#pragma once

#include <opencv2/core.hpp>

namespace vl::segmentation {

struct LineProfileSettings {
    int reach = 12;      // the profile spans -reach .. +reach px across the line (<= 32)
    int centreSlack = 4; // the darkest point is sought within +-centreSlack px of the centre
    int alongHalf = 2;   // the profile is averaged over 2 * alongHalf + 1 px along the line
    bool dark = true;    // the line is darker than its surroundings (false: brighter)
};

// Half-width at half depth of the line through `centre` (input pixels) with unit `normal`
// across it: from the darkest point near the centre, the mean distance on both sides to where
// the profile has recovered half of its depth below the level at +-reach. Returns `reach` when
// it does not recover that much within reach on a side (a wide line, or a dark band), and a
// negative value when there is no dark line there or the profile leaves the image.
// image: CV_8UC1, CV_16UC1 or CV_32FC1. Allocates nothing.
float lineHalfWidth(const cv::Mat& image, cv::Point2f centre, cv::Point2f normal,
                    const LineProfileSettings& s);

// Centre. The working resolution's centreline (skeleton pixels moved to the ridge of the
// Hessian response, then a spline) lands within about a working pixel of the line, and a
// brightness slope across the line (the LED falloff, a tendon's shading beside the vein)
// moves its darkest point off its centre. The profile is fitted with a Gaussian dip of the
// vein's blur on a linear background; the slope is absorbed by the background.
struct LineCentreSettings {
    int reach = 16;       // the profile spans -reach .. +reach px (<= 32)
    float maxShift = 6.f; // the centre is sought within +-maxShift px (<= 16) of the point,
                          // on a half-pixel grid refined by a parabola
    int alongHalf = 2;    // averaged over 2 * alongHalf + 1 px along the line
    bool dark = true;
};
// Offset (px, along `normal`) of the fitted centre from `centre`, with the dip's sigma
// `sigma` px. False when there is no dip or its best position is at the edge of the search.
bool fitLineCentre(const cv::Mat& image, cv::Point2f centre, cv::Point2f normal, float sigma,
                   const LineCentreSettings& s, float& shift);

} // namespace vl::segmentation
