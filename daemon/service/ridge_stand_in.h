// ridge_stand_in.h - STAND-IN vein detector until pipeline/segmentation (issue 4) lands: a
// single-scale Hessian ridge filter at half resolution. It is deliberately simple and is not
// the product's segmentation; the simulator's tests show how much worse it is.
#pragma once

#include <opencv2/core.hpp>

namespace vl::service {

class RidgeStandIn {
public:
    explicit RidgeStandIn(cv::Size frameSize);
    // Vein mask (CV_8UC1, 255 = vein) at half resolution.
    const cv::Mat& detect(const cv::Mat& gray8);

private:
    cv::Mat half_, blurred_, dxx_, dyy_, dxy_, mask_;
};

} // namespace vl::service
