// image_kernels.h - the small image kernels of the segmentation's per-frame path.
//
// Written here rather than taken from OpenCV because the per-frame path must not allocate
// (OpenCV's filters build a FilterEngine and row buffers on the heap on every call) and must
// stay on one core (OpenCV's functions fan out to its TBB pool). Every function works on
// caller-owned buffers; a std::vector argument is scratch whose capacity is kept between
// calls. Masks are CV_8U with 0 = out, 1 = in, unless a function says otherwise.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"

namespace vl::segmentation::kernels {

// The flood fills and the outside fill keep pixel positions packed as (y << 16) | x in an int:
// images up to this many pixels on a side (the segmenters refuse larger ones).
inline constexpr int kMaxSide = 32767;

// Whether `size` can be segmented at working resolution 1/factor: at least minWorkSide px on a
// side once reduced, at most kMaxSide at input resolution. The error names the size.
Status checkImageSize(cv::Size size, int factor, int minWorkSide);

// The top-left `size` of `buffer` as a view, growing the buffer when it is smaller. Per-frame
// work areas (the hand's bounding box) change size from frame to frame; taking views of
// buffers sized once for the whole frame keeps that from reallocating.
template <class T>
cv::Mat_<T> viewOf(cv::Mat_<T>& buffer, cv::Size size) {
    if (buffer.rows < size.height || buffer.cols < size.width)
        buffer.create(std::max(buffer.rows, size.height), std::max(buffer.cols, size.width));
    return buffer(cv::Rect(0, 0, size.width, size.height));
}

// Fills / copies an image row by row. cv::Mat::setTo allocates a temporary on every call;
// the per-frame path uses these instead. The Mat_ headers are taken by value (views share the
// pixels, and a header costs no allocation).
template <class T>
void fill(cv::Mat_<T> m, std::type_identity_t<T> v) {
    for (int y = 0; y < m.rows; ++y)
        std::fill(m.template ptr<T>(y), m.template ptr<T>(y) + m.cols, v);
}
template <class T>
void copy(const cv::Mat_<T>& src, cv::Mat_<T> dst) {
    CV_Assert(src.size() == dst.size());
    for (int y = 0; y < src.rows; ++y)
        std::copy(src.template ptr<T>(y), src.template ptr<T>(y) + src.cols,
                  dst.template ptr<T>(y));
}

// Box-averages `src` (CV_8U, CV_16U or CV_32F, one channel) by an integer factor into `dst`
// (floor(size / factor)), scaled to 0..1 by the depth's maximum (CV_32F as is). With `invert`
// the result is 1 - value, so that dark structures become bright; with `logScale` it is
// log(value) (negated when inverting), which makes a vessel's contrast independent of the
// illumination falling on it.
void downsampleBox(const cv::Mat& src, int factor, bool invert, bool logScale, cv::Mat1f& dst,
                   std::vector<float>& scratch);
// A working-resolution mask from an input-resolution 0/non-zero mask: in when at least half of
// the block is in.
void downsampleMask(const cv::Mat& src, int factor, cv::Mat1b& dst);

// Symmetric 1-D kernels, taps -r..r (size 2r+1).
void gaussianKernel(double sigma, std::vector<float>& taps);

// dst = src convolved with `taps` along x and then y; the taps are `dilation` pixels apart
// (a trous). Replicated border. src and dst may be the same Mat; tmp is a same-size buffer.
void convolveSeparable(const cv::Mat1f& src, std::span<const float> taps, int dilation,
                       cv::Mat1f& tmp, cv::Mat1f& dst, std::vector<float>& scratch);

// Replaces the pixels outside `mask` (up to `margin` pixels from it) by a smooth continuation of
// the inside values: each new ring is the mean of its already-filled 8-neighbours. Filters then
// see no false edge at the border of the field of view. Pixels further away get the mean of the
// inside. `distance` (each pixel's chessboard distance to the mask, saturated at margin + 1)
// and `order` are scratch.
void fillOutsideMask(cv::Mat1f& image, const cv::Mat1b& mask, int margin,
                     cv::Mat_<uint16_t>& distance, std::vector<int>& order);

// Binary morphology (masks of 0 and one non-zero value) with a (2r+1)^2 square, separable,
// O(1) per pixel along rows. dst may alias src.
void dilateSquare(const cv::Mat1b& src, int r, cv::Mat1b& tmp, cv::Mat1b& dst);
void erodeSquare(const cv::Mat1b& src, int r, cv::Mat1b& tmp, cv::Mat1b& dst);

// 8-connected components of the non-zero pixels: those with fewer than minArea pixels are set
// to 0. `visited` is a same-size scratch image.
void removeSmallComponents(cv::Mat1b& mask, int minArea, cv::Mat1b& visited,
                           std::vector<int>& stack, std::vector<int>& members);
// Keeps only the largest 8-connected component; returns its area.
int keepLargestComponent(cv::Mat1b& mask, cv::Mat1b& visited, std::vector<int>& stack,
                         std::vector<int>& members);
// Fills 4-connected holes (zero regions not touching the image border) of at most maxArea
// pixels (maxArea < 0: every hole).
void fillHoles(cv::Mat1b& mask, int maxArea, cv::Mat1b& visited, std::vector<int>& stack,
               std::vector<int>& members);

// Bounding box of the non-zero pixels (empty rect when none).
cv::Rect nonZeroBounds(const cv::Mat1b& mask);

// Otsu's threshold of the values of `image` inside `mask` (all pixels if mask is empty), from
// a 256-bin histogram over their range; the smallest value goes to *minValue if given.
float otsuThreshold(const cv::Mat1f& image, const cv::Mat1b& mask, float* minValue = nullptr);

// Value at `q` (0..1) of the values of `image` inside `mask`, from every `step`-th pixel of
// every `step`-th row (a robust statistic does not need all of them).
float sampleQuantile(const cv::Mat1f& image, const cv::Mat1b& mask, int step, double q,
                     bool absolute, std::vector<float>& samples);

// Chamfer (3-4) distance to the nearest seed pixel (seedId >= 0) in pixels, and that seed's
// id, for every pixel of `seedId` (CV_32S, -1 = not a seed; overwritten with the nearest id).
void nearestSeed(cv::Mat1i& seedId, cv::Mat1f& distance);

// Bilinear upsampling by an integer factor of a working-resolution map to the input
// resolution, consistent with downsampleBox's pixel centres. dst has the input size (which may
// exceed factor * src size by up to factor-1 pixels; those take the nearest value). Only the
// input pixels inside `roi` (input coordinates) are computed; the rest are set to 0.
void upsampleBilinear(const cv::Mat1f& src, int factor, cv::Rect roi, cv::Mat1f& dst,
                      std::vector<float>& scratch);
// As upsampleBilinear, then `on` where the value is >= threshold and 0 elsewhere.
void upsampleThreshold(const cv::Mat1f& src, int factor, cv::Rect roi, float threshold, uint8_t on,
                       cv::Mat1b& dst, std::vector<float>& scratch);

} // namespace vl::segmentation::kernels
