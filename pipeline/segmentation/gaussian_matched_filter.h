// gaussian_matched_filter.h - the Gaussian matched filter (GMF) vessel segmenter of Chaudhuri
// et al. 1989, the baseline the IAS paper compares its method with (Fig. 13).
//
// A vessel's cross-section is modelled as a Gaussian of width sigma; the kernel is that
// profile, lengthPx long, with its mean removed, at `angles` orientations over 180 degrees;
// the response is the maximum over orientations, thresholded at mean + threshold * std inside
// the mask, and small components are removed. It is the comparison method, not the real-time
// path: it uses OpenCV's filter2D and allocates per call.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/segmentation/segmentation_params.h"

namespace vl::segmentation {

struct GmfResult {
    cv::Mat1b mask;     // 0/255, input size
    cv::Mat1f response; // 0..1 (response scaled by its 99.5th percentile in the mask), input size
};

class GaussianMatchedFilter {
public:
    // image: CV_8UC1 / CV_16UC1 / CV_32FC1; fov: empty or CV_8UC1 of the same size. Vessel
    // polarity and the working resolution come from `p` (darkVessels, downsample); the hand
    // mask is used when fov is empty and p.hand.enabled.
    Status run(const cv::Mat& image, const cv::Mat& fov, const SegmentationParams& p,
               GmfResult& out);

    // The kernel bank for sigma/length in working pixels (exposed for tests).
    static void makeKernels(double sigma, double length, int angles, std::vector<cv::Mat1f>& out);
};

} // namespace vl::segmentation
