// iuwt.cpp - see iuwt.h.
#include "pipeline/segmentation/iuwt.h"

#include <algorithm>
#include <array>

#include "pipeline/segmentation/image_kernels.h"

namespace vl::segmentation {

namespace {
constexpr std::array<float, 5> kB3 = {1.f / 16, 4.f / 16, 6.f / 16, 4.f / 16, 1.f / 16};
} // namespace

void Iuwt::reserve(cv::Size s) {
    for (cv::Mat1f* m : {&a_, &b_, &tmp_, &keep_})
        kernels::viewOf(*m, s);
    scratch_.reserve(static_cast<size_t>(s.width) + 2048);
}

void Iuwt::compute(const cv::Mat1f& src, const IuwtParams& p, cv::Mat1f& enhanced,
                   cv::Mat1f* smoothed) {
    const int first = std::clamp(p.firstLevel, 1, 8);
    const int last = std::clamp(p.lastLevel, first, 8);
    cv::Mat1f a = kernels::viewOf(a_, src.size());
    cv::Mat1f b = kernels::viewOf(b_, src.size());
    cv::Mat1f tmp = kernels::viewOf(tmp_, src.size());
    cv::Mat1f keep = kernels::viewOf(keep_, src.size());
    CV_Assert(enhanced.size() == src.size());
    // c_{first-1} is kept; c_0 is the source itself.
    const cv::Mat1f* current = &src;
    cv::Mat1f* bufs[2] = {&a, &b};
    int which = 0;
    if (first == 1)
        kernels::copy(src, keep);
    for (int j = 1; j <= last; ++j) {
        cv::Mat1f& next = *bufs[which];
        kernels::convolveSeparable(*current, kB3, 1 << (j - 1), tmp, next, scratch_);
        current = &next;
        which ^= 1;
        if (j == first - 1)
            kernels::copy(*current, keep);
    }
    for (int y = 0; y < src.rows; ++y) {
        const float* __restrict k = keep.ptr<float>(y);
        const float* __restrict c = current->ptr<float>(y);
        float* __restrict e = enhanced.ptr<float>(y);
        for (int x = 0; x < src.cols; ++x)
            e[x] = k[x] - c[x];
    }
    if (smoothed) {
        CV_Assert(smoothed->size() == src.size());
        kernels::copy(keep, *smoothed);
    }
}

void Iuwt::contrast(const cv::Mat1f& src, int smoothLevel, int backgroundLevel, cv::Mat1f& out) {
    IuwtParams p;
    p.firstLevel = std::clamp(smoothLevel + 1, 1, 8);
    p.lastLevel = std::clamp(backgroundLevel, p.firstLevel, 8);
    compute(src, p, out);
}

} // namespace vl::segmentation
