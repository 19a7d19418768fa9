// hand_mask.cpp - see hand_mask.h.
#include "pipeline/segmentation/hand_mask.h"

#include <algorithm>
#include <cmath>

#include "pipeline/segmentation/image_kernels.h"

namespace vl::segmentation {

double HandMasker::compute(const cv::Mat1f& image, bool inverted, const HandMaskParams& p,
                           double pxScale, cv::Mat1b& mask) {
    const cv::Size size = image.size();
    cv::Mat1f smooth = kernels::viewOf(smooth_, size);
    cv::Mat1f tmp = kernels::viewOf(tmp_, size);
    CV_Assert(mask.size() == size);
    const int r = std::max(0, static_cast<int>(std::lround(0.5 * p.smoothPx * pxScale)));
    taps_.assign(static_cast<size_t>(2 * r + 1), 1.f / static_cast<float>(2 * r + 1));
    kernels::convolveSeparable(image, taps_, 1, tmp, smooth, scratch_);
    if (inverted)
        for (int y = 0; y < size.height; ++y) {
            float* s = smooth.ptr<float>(y);
            for (int x = 0; x < size.width; ++x)
                s[x] = -s[x];
        }
    float lo = 0.f;
    const float otsu = kernels::otsuThreshold(smooth, cv::Mat1b(), &lo);
    const float thr = lo + static_cast<float>(p.thresholdScale) * (otsu - lo);
    for (int y = 0; y < size.height; ++y) {
        const float* s = smooth.ptr<float>(y);
        uint8_t* m = mask.ptr<uint8_t>(y);
        for (int x = 0; x < size.width; ++x)
            m[x] = s[x] > thr ? 1 : 0;
    }
    cv::Mat1b visited = kernels::viewOf(visited_, size);
    const int area = kernels::keepLargestComponent(mask, visited, stack_, members_);
    const double total = static_cast<double>(size.area());
    if (area < p.minAreaFraction * total) {
        mask.setTo(0);
        return 0.0;
    }
    kernels::fillHoles(mask, -1, visited, stack_, members_);
    const int e = static_cast<int>(std::lround(p.borderPx * pxScale));
    if (e > 0) {
        cv::Mat1b et = kernels::viewOf(erodeTmp_, size);
        kernels::erodeSquare(mask, e, et, mask);
    }
    int64_t inside = 0;
    for (int y = 0; y < size.height; ++y) {
        const uint8_t* m = mask.ptr<uint8_t>(y);
        for (int x = 0; x < size.width; ++x)
            inside += m[x];
    }
    return static_cast<double>(inside) / total;
}

double HandMasker::compute(const cv::Mat& frame, int downsample, const HandMaskParams& p,
                           cv::Mat1b& mask) {
    const int f = std::max(1, downsample);
    kernels::downsampleBox(frame, f, false, false, work_, scratch_);
    small_.create(work_.size());
    const double share = compute(work_, false, p, 1.0 / f, small_);
    // Back to the input size: each working pixel covers an f x f block; the last partial
    // blocks take the nearest working pixel.
    mask.create(frame.size());
    for (int y = 0; y < frame.rows; ++y) {
        const int sy = std::min(y / f, small_.rows - 1);
        const uint8_t* s = small_.ptr<uint8_t>(sy);
        uint8_t* m = mask.ptr<uint8_t>(y);
        for (int x = 0; x < frame.cols; ++x)
            m[x] = s[std::min(x / f, small_.cols - 1)] ? 255 : 0;
    }
    return share;
}

} // namespace vl::segmentation
