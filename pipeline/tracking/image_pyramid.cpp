// image_pyramid.cpp - see image_pyramid.h.
#include "pipeline/tracking/image_pyramid.h"

#include <algorithm>

namespace vl::tracking {

namespace {

// Central differences, one-sided at the border (the edge pixel repeated). The interior of each
// row is a plain loop (vectorised); the two edge columns are done apart.
void gradients(const cv::Mat1f& img, cv::Mat1f& gx, cv::Mat1f& gy) {
    gx.create(img.size());
    gy.create(img.size());
    const int w = img.cols, h = img.rows;
    for (int y = 0; y < h; ++y) {
        const float* __restrict r = img.ptr<float>(y);
        const float* __restrict up = img.ptr<float>(std::max(0, y - 1));
        const float* __restrict dn = img.ptr<float>(std::min(h - 1, y + 1));
        float* __restrict ox = gx.ptr<float>(y);
        float* __restrict oy = gy.ptr<float>(y);
        for (int x = 0; x < w; ++x)
            oy[x] = 0.5f * (dn[x] - up[x]);
        if (w == 1) {
            ox[0] = 0.f;
            continue;
        }
        ox[0] = 0.5f * (r[1] - r[0]);
        for (int x = 1; x + 1 < w; ++x)
            ox[x] = 0.5f * (r[x + 1] - r[x - 1]);
        ox[w - 1] = 0.5f * (r[w - 1] - r[w - 2]);
    }
}

} // namespace

void ImagePyramid::build(const cv::Mat& frame, int levels) {
    CV_Assert(frame.type() == CV_8UC1);
    levels_ = std::clamp(levels, 1, kMaxLevels);
    // Level 0: 2x2 box of the 8-bit frame.
    {
        const int w = frame.cols / 2, h = frame.rows / 2;
        cv::Mat1f& out = image_[0];
        out.create(h, w);
        for (int y = 0; y < h; ++y) {
            const uint8_t* a = frame.ptr<uint8_t>(2 * y);
            const uint8_t* b = frame.ptr<uint8_t>(2 * y + 1);
            float* o = out.ptr<float>(y);
            for (int x = 0; x < w; ++x)
                o[x] =
                    0.25f * static_cast<float>(a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1]);
        }
    }
    for (int l = 1; l < levels_; ++l) {
        const cv::Mat1f& in = image_[static_cast<size_t>(l - 1)];
        cv::Mat1f& out = image_[static_cast<size_t>(l)];
        const int w = in.cols / 2, h = in.rows / 2;
        out.create(h, w);
        for (int y = 0; y < h; ++y) {
            const float* a = in.ptr<float>(2 * y);
            const float* b = in.ptr<float>(2 * y + 1);
            float* o = out.ptr<float>(y);
            for (int x = 0; x < w; ++x)
                o[x] = 0.25f * (a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1]);
        }
    }
    for (int l = 0; l < levels_; ++l)
        gradients(image_[static_cast<size_t>(l)], gx_[static_cast<size_t>(l)],
                  gy_[static_cast<size_t>(l)]);
}

} // namespace vl::tracking
