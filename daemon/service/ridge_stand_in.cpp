// ridge_stand_in.cpp
#include "daemon/service/ridge_stand_in.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace vl::service {

RidgeStandIn::RidgeStandIn(cv::Size frameSize) {
    const cv::Size half(frameSize.width / 2, frameSize.height / 2);
    half_.create(half, CV_8UC1);
    for (cv::Mat* m : {&blurred_, &dxx_, &dyy_, &dxy_})
        m->create(half, CV_32F);
    mask_.create(half, CV_8UC1);
}

const cv::Mat& RidgeStandIn::detect(const cv::Mat& gray8) {
    cv::resize(gray8, half_, half_.size(), 0, 0, cv::INTER_AREA);
    half_.convertTo(blurred_, CV_32F);
    cv::GaussianBlur(blurred_, blurred_, cv::Size(0, 0), 3.0);
    cv::Sobel(blurred_, dxx_, CV_32F, 2, 0, 3);
    cv::Sobel(blurred_, dyy_, CV_32F, 0, 2, 3);
    cv::Sobel(blurred_, dxy_, CV_32F, 1, 1, 3);
    // A dark line on brighter skin has a large positive second derivative across it: the
    // larger Hessian eigenvalue, relative to the local brightness (contrast, not level).
    for (int y = 0; y < mask_.rows; ++y) {
        const float* a = dxx_.ptr<float>(y);
        const float* b = dyy_.ptr<float>(y);
        const float* c = dxy_.ptr<float>(y);
        const float* g = blurred_.ptr<float>(y);
        uint8_t* m = mask_.ptr<uint8_t>(y);
        for (int x = 0; x < mask_.cols; ++x) {
            const float tr = 0.5f * (a[x] + b[x]);
            const float disc = std::sqrt(0.25f * (a[x] - b[x]) * (a[x] - b[x]) + c[x] * c[x]);
            const float l2 = tr + disc;
            m[x] = (g[x] > 30.0f && l2 > 0.012f * g[x]) ? 255 : 0;
        }
    }
    return mask_;
}

} // namespace vl::service
