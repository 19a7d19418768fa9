// line_sharpness.h - how sharp a dark line is in the input image: the test that tells a mark on
// the skin (a crease, a hair) from a vein under it.
//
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

} // namespace vl::segmentation
