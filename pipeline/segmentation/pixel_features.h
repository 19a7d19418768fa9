// pixel_features.h - the per-pixel features of the supervised vessel classifier
// (vessel_classifier.h): what the IAS segmentation found, plus the classic line filters of
// retinal vessel classification, one value per pixel each.
//
// The IAS method (segmenter.h) decides a pixel by rules with thresholds; on retinal images it
// loses most where thin vessels sit under the threshold and where the refinement's region
// widens a vessel by a pixel. A classifier trained on labelled images weighs the same evidence
// per pixel instead. Its features, all on the image with the vessels made bright:
//   - the intensity against its 31 px mean;
//   - Gabor responses at 4 scales (Soares et al. 2006), the maximum over 18 orientations;
//   - line detector responses of lengths 1..15 in a 15 px window (Ricci and Perfetti 2007),
//     each the best line mean over 12 orientations minus the window mean;
//   - the largest Hessian eigenvalue at 5 scales (scale-normalised);
//   - the IUWT wavelet planes 1-5;
//   - the IAS result: its soft map, its mask, and the signed distance to the mask's edge
//     (positive inside, clamped at 10 px).
// Outside the FOV the image is first extended by repeated neighbour means, so that the filters
// do not answer the FOV's rim. Each feature is standardised over the FOV of its own image
// (mean 0, deviation 1): the classifier then sees the same ranges on bright and dark images.
// Not a per-frame path: it allocates and costs ~0.5 s on a 565x584 image (OpenCV filters).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"

namespace vl::segmentation {

class PixelFeatures {
public:
    // The names of the features, in the order of compute()'s maps. A classifier model stores
    // them, so that a model trained on other features is refused instead of misread.
    static const std::vector<std::string>& names();

    // image: CV_8UC1 / CV_16UC1 / CV_32FC1; fov: CV_8UC1 of the image's size, non-zero =
    // inside; iasSoft / iasMask: the IAS segmentation of this image (CV_32FC1 0..1 and CV_8UC1
    // 0/255, the image's size). darkVessels: the vessels are darker than their background.
    // maps receives names().size() CV_32FC1 maps of the image's size.
    static Status compute(const cv::Mat& image, const cv::Mat1b& fov, const cv::Mat1f& iasSoft,
                          const cv::Mat1b& iasMask, bool darkVessels, std::vector<cv::Mat1f>& maps);
};

} // namespace vl::segmentation
