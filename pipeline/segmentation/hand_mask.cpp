// hand_mask.cpp - see hand_mask.h.
#include "pipeline/segmentation/hand_mask.h"

#include <algorithm>
#include <cmath>

#include "pipeline/segmentation/image_kernels.h"

namespace vl::segmentation {

void HandMasker::reserve(cv::Size s) {
    const cv::Size hs(std::max(1, s.width / 2), std::max(1, s.height / 2));
    for (cv::Mat1f* m : {&smooth_, &tmp_, &work_})
        kernels::viewOf(*m, hs);
    kernels::viewOf(small_, hs);
    kernels::viewOf(removed_, hs);
    kernels::viewOf(visited_, hs);
    kernels::viewOf(erodeTmp_, s);
    taps_.reserve(1024);
    scratch_.reserve(static_cast<size_t>(s.width) + 2048);
    stack_.reserve(static_cast<size_t>(hs.area()));
    members_.reserve(static_cast<size_t>(hs.area()));
}

double HandMasker::compute(const cv::Mat1f& image, bool inverted, const HandMaskParams& p,
                           double pxScale, cv::Mat1b& mask, cv::Mat1b* core) {
    const cv::Size size = image.size();
    CV_Assert(mask.size() == size);
    // The silhouette does not need the working resolution: the mask is found at half of it
    // (a quarter of the pixels for the component floods) and eroded at full working size.
    const cv::Size hs(std::max(1, size.width / 2), std::max(1, size.height / 2));
    cv::Mat1f half = kernels::viewOf(smooth_, hs);
    for (int y = 0; y < hs.height; ++y) {
        const float* a = image.ptr<float>(std::min(2 * y, size.height - 1));
        const float* b = image.ptr<float>(std::min(2 * y + 1, size.height - 1));
        float* o = half.ptr<float>(y);
        for (int x = 0; x < hs.width; ++x) {
            const int x0 = std::min(2 * x, size.width - 1),
                      x1 = std::min(2 * x + 1, size.width - 1);
            const float v = 0.25f * (a[x0] + a[x1] + b[x0] + b[x1]);
            o[x] = inverted ? -v : v;
        }
    }
    cv::Mat1f blurred = kernels::viewOf(work_, hs);
    cv::Mat1f tmp = kernels::viewOf(tmp_, hs);
    const int r = std::max(0, static_cast<int>(std::lround(0.25 * p.smoothPx * pxScale)));
    taps_.assign(static_cast<size_t>(2 * r + 1), 1.f / static_cast<float>(2 * r + 1));
    kernels::convolveSeparable(half, taps_, 1, tmp, blurred, scratch_);
    float lo = 0.f;
    const float otsu = kernels::otsuThreshold(blurred, cv::Mat1b(), &lo);
    const float thr = lo + static_cast<float>(p.thresholdScale) * (otsu - lo);
    cv::Mat1b small = kernels::viewOf(small_, hs);
    for (int y = 0; y < hs.height; ++y) {
        const float* v = blurred.ptr<float>(y);
        uint8_t* m = small.ptr<uint8_t>(y);
        for (int x = 0; x < hs.width; ++x)
            m[x] = v[x] > thr ? 1 : 0;
    }
    cv::Mat1b visited = kernels::viewOf(visited_, hs);
    const int area = kernels::keepLargestComponent(small, visited, stack_, members_);
    if (area < p.minAreaFraction * static_cast<double>(hs.area())) {
        kernels::fill(mask, 0);
        return 0.0;
    }
    kernels::fillHoles(small, -1, visited, stack_, members_);
    // `mask` is the hand (less the mixed pixels at its silhouette): the continuation outside
    // it starts at the real silhouette, so the kink it leaves there falls outside `core`, which
    // is eroded by borderPx (and has the fingers opened away).
    const auto toWork = [&](const cv::Mat1b& halfMask, cv::Mat1b& out, int erode) {
        for (int y = 0; y < size.height; ++y) {
            const uint8_t* m = halfMask.ptr<uint8_t>(std::min(y / 2, hs.height - 1));
            uint8_t* o = out.ptr<uint8_t>(y);
            for (int x = 0; x < size.width; ++x)
                o[x] = m[std::min(x / 2, hs.width - 1)];
        }
        if (erode > 0) {
            cv::Mat1b et = kernels::viewOf(erodeTmp_, size);
            kernels::erodeSquare(out, erode, et, out);
        }
    };
    const int border = static_cast<int>(std::lround(p.borderPx * pxScale));
    toWork(small, mask, core ? 1 : border);
    if (core) {
        CV_Assert(core->size() == size);
        // Fingers are narrower than the back of the hand: an opening with a square as wide as
        // a finger removes them (and the folds at their roots, which look like veins).
        const int o = static_cast<int>(std::lround(0.25 * p.fingerWidthPx * pxScale));
        if (o > 0) {
            cv::Mat1b et = kernels::viewOf(erodeTmp_, hs);
            cv::Mat1b removed = kernels::viewOf(removed_, hs);
            kernels::copy(small, removed);
            kernels::erodeSquare(small, o, et, small);
            kernels::dilateSquare(small, o, et, small);
            const int opened = kernels::keepLargestComponent(small, visited, stack_, members_);
            // Most of the hand narrower than a "finger": the hand is smaller in the image than
            // the lengths assume (another camera, a capture at a lower resolution, a child's
            // hand). Search all of it rather than none of it.
            const bool keepAll = 2 * opened < area;
            if (keepAll)
                kernels::copy(removed, small);
            // The folds where the fingers join the hand (knuckles, the thumb's web) lie inside
            // the opened mask; keep a margin from every part the opening removed.
            const int m = static_cast<int>(std::lround(0.5 * p.fingerRootMarginPx * pxScale));
            if (m > 0 && !keepAll) {
                for (int y = 0; y < hs.height; ++y) {
                    uint8_t* rm = removed.ptr<uint8_t>(y);
                    const uint8_t* k = small.ptr<uint8_t>(y);
                    for (int x = 0; x < hs.width; ++x)
                        rm[x] = rm[x] && !k[x] ? 1 : 0;
                }
                kernels::dilateSquare(removed, m, et, removed);
                for (int y = 0; y < hs.height; ++y) {
                    const uint8_t* rm = removed.ptr<uint8_t>(y);
                    uint8_t* k = small.ptr<uint8_t>(y);
                    for (int x = 0; x < hs.width; ++x)
                        k[x] = rm[x] ? 0 : k[x];
                }
            }
        }
        toWork(small, *core, border);
    }
    int64_t inside = 0;
    for (int y = 0; y < size.height; ++y) {
        const uint8_t* m = mask.ptr<uint8_t>(y);
        for (int x = 0; x < size.width; ++x)
            inside += m[x];
    }
    return static_cast<double>(inside) / static_cast<double>(size.area());
}

double HandMasker::compute(const cv::Mat& frame, int downsample, const HandMaskParams& p,
                           cv::Mat1b& mask) {
    const int f = std::max(1, downsample);
    kernels::downsampleBox(frame, f, false, false, frameWork_, scratch_);
    cv::Mat1b workMask(frameWork_.size());
    const double share = compute(frameWork_, false, p, 1.0 / f, workMask);
    // Back to the input size: each working pixel covers an f x f block; the last partial
    // blocks take the nearest working pixel.
    mask.create(frame.size());
    for (int y = 0; y < frame.rows; ++y) {
        const int sy = std::min(y / f, workMask.rows - 1);
        const uint8_t* s = workMask.ptr<uint8_t>(sy);
        uint8_t* m = mask.ptr<uint8_t>(y);
        for (int x = 0; x < frame.cols; ++x)
            m[x] = s[std::min(x / f, workMask.cols - 1)] ? 255 : 0;
    }
    return share;
}

} // namespace vl::segmentation
