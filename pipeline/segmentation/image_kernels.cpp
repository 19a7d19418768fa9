// image_kernels.cpp - see image_kernels.h. The loops are written so that the compiler can
// vectorise the inner ones (contiguous rows, no aliasing through __restrict).
#include "pipeline/segmentation/image_kernels.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace vl::segmentation::kernels {

Status checkImageSize(cv::Size size, int factor, int minWorkSide) {
    const auto describe = [&] {
        return "image is " + std::to_string(size.width) + "x" + std::to_string(size.height);
    };
    if (size.width < minWorkSide * factor || size.height < minWorkSide * factor)
        return Error::badInput(describe() + ", too small for downsample " + std::to_string(factor));
    if (size.width > kMaxSide || size.height > kMaxSide)
        return Error::badInput(describe() + ", larger than " + std::to_string(kMaxSide) +
                               " px on a side");
    return {};
}

namespace {

// Keeps log() finite on black pixels; 1/64 of full scale is below any useful skin signal.
constexpr float kLogOffset = 1.f / 64.f;

template <class T>
void downsampleTyped(const cv::Mat& src, int f, bool invert, bool logScale, float scale,
                     cv::Mat1f& dst, std::vector<float>& acc) {
    const int w = src.cols / f;
    const int h = src.rows / f;
    dst.create(h, w);
    acc.resize(static_cast<size_t>(src.cols));
    float* __restrict a = acc.data();
    const float norm = scale / static_cast<float>(f * f);
    for (int oy = 0; oy < h; ++oy) {
        std::fill(acc.begin(), acc.end(), 0.f);
        for (int k = 0; k < f; ++k) {
            const T* __restrict s = src.ptr<T>(oy * f + k);
            for (int x = 0; x < src.cols; ++x)
                a[x] += static_cast<float>(s[x]);
        }
        float* __restrict d = dst.ptr<float>(oy);
        for (int ox = 0; ox < w; ++ox) {
            float sum = 0.f;
            for (int k = 0; k < f; ++k)
                sum += a[ox * f + k];
            const float v = sum * norm;
            if (logScale)
                d[ox] = invert ? -std::log(v + kLogOffset) : std::log(v + kLogOffset);
            else
                d[ox] = invert ? 1.f - v : v;
        }
    }
}

// Scanline flood fill from (seedY, seedX) over the pixels where canFill(y, x), calling
// mark(y, x) once for each (mark must make canFill false there). Whole runs of a row are taken
// at once and only the start of each run in the rows above and below is stacked, which keeps
// the stack short and the work per pixel to a few loads; a pixel-by-pixel flood spent most of
// its time on the stack and on index divisions. Eight-connected fills look one pixel past the
// run's ends in the neighbouring rows. The stack holds (y << 16) | x.
template <class CanFill, class Mark>
void spanFlood(int w, int h, int seedY, int seedX, bool eightConnected, std::vector<int>& stack,
               CanFill&& canFill, Mark&& mark) {
    stack.clear();
    stack.push_back((seedY << 16) | seedX);
    while (!stack.empty()) {
        const int y = stack.back() >> 16;
        const int x = stack.back() & 0xffff;
        stack.pop_back();
        if (!canFill(y, x))
            continue;
        int xl = x, xr = x;
        while (xl > 0 && canFill(y, xl - 1))
            --xl;
        while (xr + 1 < w && canFill(y, xr + 1))
            ++xr;
        for (int xx = xl; xx <= xr; ++xx)
            mark(y, xx);
        const int a = eightConnected ? std::max(0, xl - 1) : xl;
        const int b = eightConnected ? std::min(w - 1, xr + 1) : xr;
        for (const int ny : {y - 1, y + 1}) {
            if (ny < 0 || ny >= h)
                continue;
            bool inRun = false;
            for (int xx = a; xx <= b; ++xx) {
                const bool c = canFill(ny, xx);
                if (c && !inRun)
                    stack.push_back((ny << 16) | xx);
                inRun = c;
            }
        }
    }
}

// Flood fill from `seed` (y * cols + x) over pixels where mask != 0 and visited == 0; fills
// `members` with the component's pixel indices and marks them visited.
void flood(const cv::Mat1b& mask, cv::Mat1b& visited, int seed, bool eightConnected,
           std::vector<int>& stack, std::vector<int>& members) {
    const int w = mask.cols;
    members.clear();
    spanFlood(
        w, mask.rows, seed / w, seed % w, eightConnected, stack,
        [&](int y, int x) {
            return mask.ptr<uint8_t>(y)[x] != 0 && visited.ptr<uint8_t>(y)[x] == 0;
        },
        [&](int y, int x) {
            visited.ptr<uint8_t>(y)[x] = 1;
            members.push_back(y * w + x);
        });
}

template <class Emit>
void upsampleRows(const cv::Mat1f& src, int f, cv::Rect roi, cv::Size dstSize,
                  std::vector<float>& scratch, Emit&& emit) {
    // Work pixel u has its centre at input coordinate f*u + (f-1)/2, so input pixel x samples
    // the work image at u = (x - (f-1)/2) / f.
    const int sw = src.cols;
    const int sh = src.rows;
    const float half = 0.5f * static_cast<float>(f - 1);
    const float inv = 1.f / static_cast<float>(f);
    scratch.resize(static_cast<size_t>(sw) + 2 * static_cast<size_t>(dstSize.width));
    float* row = scratch.data();
    float* wx = row + sw;
    float* x0 = wx + dstSize.width; // integer indices, exact in a float below 2^24
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
        float u = (static_cast<float>(x) - half) * inv;
        u = std::clamp(u, 0.f, static_cast<float>(sw - 1));
        int i = std::min(static_cast<int>(u), sw - 2 < 0 ? 0 : sw - 2);
        x0[x] = static_cast<float>(i);
        wx[x] = sw > 1 ? u - static_cast<float>(i) : 0.f;
    }
    for (int y = roi.y; y < roi.y + roi.height; ++y) {
        float v = (static_cast<float>(y) - half) * inv;
        v = std::clamp(v, 0.f, static_cast<float>(sh - 1));
        const int j = std::min(static_cast<int>(v), sh - 2 < 0 ? 0 : sh - 2);
        const float wy = sh > 1 ? v - static_cast<float>(j) : 0.f;
        const float* __restrict a = src.ptr<float>(j);
        const float* __restrict b = src.ptr<float>(std::min(j + 1, sh - 1));
        for (int u = 0; u < sw; ++u)
            row[u] = a[u] + wy * (b[u] - a[u]);
        const int xEnd = roi.x + roi.width;
        emit(
            y,
            [&](int x) {
                const int i = static_cast<int>(x0[x]);
                const float r0 = row[i];
                const float r1 = row[std::min(i + 1, sw - 1)];
                return r0 + wx[x] * (r1 - r0);
            },
            roi.x, xEnd);
    }
}

// 8-bit input: the block sums are small integers, so they are summed as such and mapped
// through a table (which also makes the log free).
void downsample8(const cv::Mat& src, int f, bool invert, bool logScale, cv::Mat1f& dst,
                 std::vector<float>& scratch) {
    const int w = src.cols / f;
    const int h = src.rows / f;
    dst.create(h, w);
    const int maxSum = 255 * f * f;
    const size_t lutSize = static_cast<size_t>(maxSum) + 1;
    // scratch: [LUT | row accumulator as uint16 pairs]; uint16 is enough for 8 rows of 255.
    scratch.resize(lutSize + static_cast<size_t>(src.cols) / 2 + 1);
    float* lut = scratch.data();
    const float norm = 1.f / static_cast<float>(maxSum);
    for (int v = 0; v <= maxSum; ++v) {
        const float x = static_cast<float>(v) * norm;
        lut[v] = logScale ? (invert ? -std::log(x + kLogOffset) : std::log(x + kLogOffset))
                          : (invert ? 1.f - x : x);
    }
    uint16_t* acc = reinterpret_cast<uint16_t*>(lut + lutSize);
    for (int oy = 0; oy < h; ++oy) {
        std::fill(acc, acc + src.cols, uint16_t{0});
        for (int k = 0; k < f; ++k) {
            const uint8_t* __restrict s = src.ptr<uint8_t>(oy * f + k);
            uint16_t* __restrict a = acc;
            for (int x = 0; x < src.cols; ++x)
                a[x] = static_cast<uint16_t>(a[x] + s[x]);
        }
        float* __restrict d = dst.ptr<float>(oy);
        for (int ox = 0; ox < w; ++ox) {
            int sum = 0;
            for (int k = 0; k < f; ++k)
                sum += acc[ox * f + k];
            d[ox] = lut[sum];
        }
    }
}

} // namespace

void downsampleBox(const cv::Mat& src, int factor, bool invert, bool logScale, cv::Mat1f& dst,
                   std::vector<float>& scratch) {
    CV_Assert(src.channels() == 1 && factor >= 1);
    switch (src.depth()) {
    case CV_8U:
        if (factor <= 8) {
            downsample8(src, factor, invert, logScale, dst, scratch);
            break;
        }
        downsampleTyped<uint8_t>(src, factor, invert, logScale, 1.f / 255.f, dst, scratch);
        break;
    case CV_16U:
        downsampleTyped<uint16_t>(src, factor, invert, logScale, 1.f / 65535.f, dst, scratch);
        break;
    case CV_32F:
        downsampleTyped<float>(src, factor, invert, logScale, 1.f, dst, scratch);
        break;
    default:
        CV_Error(cv::Error::StsUnsupportedFormat, "downsampleBox: 8U, 16U or 32F expected");
    }
}

void downsampleMask(const cv::Mat& src, int factor, cv::Mat1b& dst) {
    CV_Assert(src.type() == CV_8UC1 && factor >= 1);
    const int w = src.cols / factor;
    const int h = src.rows / factor;
    dst.create(h, w);
    const int need = (factor * factor + 1) / 2;
    for (int oy = 0; oy < h; ++oy) {
        uint8_t* d = dst.ptr<uint8_t>(oy);
        for (int ox = 0; ox < w; ++ox) {
            int n = 0;
            for (int k = 0; k < factor; ++k) {
                const uint8_t* s = src.ptr<uint8_t>(oy * factor + k) + ox * factor;
                for (int j = 0; j < factor; ++j)
                    n += s[j] != 0;
            }
            d[ox] = n >= need ? 1 : 0;
        }
    }
}

void gaussianKernel(double sigma, std::vector<float>& taps) {
    const int r = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
    taps.resize(static_cast<size_t>(2 * r + 1));
    double sum = 0;
    for (int i = -r; i <= r; ++i) {
        const double v = std::exp(-0.5 * i * i / (sigma * sigma));
        taps[static_cast<size_t>(i + r)] = static_cast<float>(v);
        sum += v;
    }
    for (float& t : taps)
        t = static_cast<float>(t / sum);
}

void convolveSeparable(const cv::Mat1f& src, std::span<const float> taps, int dilation,
                       cv::Mat1f& tmp, cv::Mat1f& dst, std::vector<float>& scratch) {
    const int w = src.cols;
    const int h = src.rows;
    const int r = static_cast<int>(taps.size() / 2);
    const int reach = r * dilation;
    CV_Assert(tmp.size() == src.size() && dst.size() == src.size());
    scratch.resize(static_cast<size_t>(w + 2 * reach));
    float* __restrict pad = scratch.data();
    const float* t = taps.data();
    // Rows: src -> tmp, through a padded copy of the row (replicated border).
    for (int y = 0; y < h; ++y) {
        const float* s = src.ptr<float>(y);
        std::fill(pad, pad + reach, s[0]);
        std::copy(s, s + w, pad + reach);
        std::fill(pad + reach + w, pad + 2 * reach + w, s[w - 1]);
        float* __restrict o = tmp.ptr<float>(y);
        const float* c = pad + reach;
        const float tc = t[r];
        for (int x = 0; x < w; ++x)
            o[x] = tc * c[x];
        for (int k = 1; k <= r; ++k) {
            const float tk = t[r + k];
            const float* lo = c - k * dilation;
            const float* hi = c + k * dilation;
            for (int x = 0; x < w; ++x)
                o[x] += tk * (lo[x] + hi[x]);
        }
    }
    // Columns: tmp -> dst, rows combined whole (replicated border).
    for (int y = 0; y < h; ++y) {
        float* __restrict o = dst.ptr<float>(y);
        const float* __restrict c = tmp.ptr<float>(y);
        const float tc = t[r];
        for (int x = 0; x < w; ++x)
            o[x] = tc * c[x];
        for (int k = 1; k <= r; ++k) {
            const float tk = t[r + k];
            const float* __restrict lo = tmp.ptr<float>(std::max(0, y - k * dilation));
            const float* __restrict hi = tmp.ptr<float>(std::min(h - 1, y + k * dilation));
            for (int x = 0; x < w; ++x)
                o[x] += tk * (lo[x] + hi[x]);
        }
    }
}

namespace {
// One row of a two-pass chessboard distance transform (distances below 32767): the three
// neighbours in the row the pass came from (`prev`, none on the first row), a loop that
// vectorises, then the neighbour before it along the row, a running minimum.
void chessboardRow(uint16_t* __restrict d, const uint16_t* __restrict prev, int w, bool forward) {
    const auto plusOne = [](uint16_t v) { return static_cast<uint16_t>(v + 1); };
    if (prev) {
        if (w == 1) {
            d[0] = std::min(d[0], plusOne(prev[0]));
        } else {
            d[0] = std::min(d[0], plusOne(std::min(prev[0], prev[1])));
            for (int x = 1; x + 1 < w; ++x)
                d[x] =
                    std::min(d[x], plusOne(std::min(std::min(prev[x - 1], prev[x]), prev[x + 1])));
            d[w - 1] = std::min(d[w - 1], plusOne(std::min(prev[w - 2], prev[w - 1])));
        }
    }
    if (forward)
        for (int x = 1; x < w; ++x)
            d[x] = std::min(d[x], plusOne(d[x - 1]));
    else
        for (int x = w - 2; x >= 0; --x)
            d[x] = std::min(d[x], plusOne(d[x + 1]));
}
} // namespace

void fillOutsideMask(cv::Mat1f& image, const cv::Mat1b& mask, int margin,
                     cv::Mat_<uint16_t>& distance, std::vector<int>& order) {
    const int w = image.cols;
    const int h = image.rows;
    distance.create(h, w);
    double insideSum = 0;
    int64_t insideCount = 0;
    // Ring k (k = 1..margin) is the set of outside pixels at chessboard distance k from the
    // inside: the 8-connected rings an onion peeling would grow, found here by a two-pass
    // distance transform (exact for the chessboard metric) instead of a queue whose every pixel
    // tests its neighbours' state twice. Distances saturate at `far`; none inside the image
    // exceeds its longer side, so `order` needs at most its area + max(w, h) + 2 entries.
    const int far = std::clamp(margin, 0, std::min(32766, std::max(w, h))) + 1;
    const auto farValue = static_cast<uint16_t>(far);
    for (int y = 0; y < h; ++y) {
        const uint8_t* m = mask.ptr<uint8_t>(y);
        uint16_t* d = distance.ptr<uint16_t>(y);
        const float* v = image.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            d[x] = m[x] ? uint16_t{0} : farValue;
            if (m[x]) {
                insideSum += v[x];
                ++insideCount;
            }
        }
    }
    if (insideCount == 0 || insideCount == static_cast<int64_t>(w) * h)
        return;
    const float insideMean = static_cast<float>(insideSum / static_cast<double>(insideCount));
    for (int y = 0; y < h; ++y) // forward: the row above, then the left neighbour
        chessboardRow(distance.ptr<uint16_t>(y), y > 0 ? distance.ptr<uint16_t>(y - 1) : nullptr, w,
                      true);
    for (int y = h - 1; y >= 0; --y) // backward: the row below, then the right neighbour
        chessboardRow(distance.ptr<uint16_t>(y),
                      y + 1 < h ? distance.ptr<uint16_t>(y + 1) : nullptr, w, false);
    // The ring pixels in ring order (a counting sort on the distance), packed (y << 16) | x.
    const size_t rings = static_cast<size_t>(far);
    order.assign(rings + 1, 0); // ring starts first, then the pixels after them
    for (int y = 0; y < h; ++y) {
        const uint16_t* d = distance.ptr<uint16_t>(y);
        for (int x = 0; x < w; ++x)
            if (d[x] > 0 && d[x] < far)
                ++order[d[x]];
    }
    size_t total = 0;
    for (size_t k = 1; k < rings; ++k) {
        const size_t n = static_cast<size_t>(order[k]);
        order[k] = static_cast<int>(total);
        total += n;
    }
    const size_t base = rings + 1;
    order.resize(base + total);
    for (int y = 0; y < h; ++y) {
        const uint16_t* d = distance.ptr<uint16_t>(y);
        for (int x = 0; x < w; ++x)
            if (d[x] > 0 && d[x] < far)
                order[base + static_cast<size_t>(order[d[x]]++)] = (y << 16) | x;
    }
    // Each ring pixel is the mean of its neighbours one ring further in (the inside for the
    // first ring), summed in raster order; they are filled by then.
    for (size_t i = base; i < order.size(); ++i) {
        const int y = order[i] >> 16;
        const int x = order[i] & 0xffff;
        const int y0 = std::max(0, y - 1), y1 = std::min(h - 1, y + 1);
        const int x0 = std::max(0, x - 1), x1 = std::min(w - 1, x + 1);
        const int inner = distance(y, x) - 1;
        float sum = 0.f;
        int n = 0;
        for (int yy = y0; yy <= y1; ++yy) {
            const uint16_t* d = distance.ptr<uint16_t>(yy);
            const float* v = image.ptr<float>(yy);
            for (int xx = x0; xx <= x1; ++xx) {
                const bool take = d[xx] == inner;
                sum += take ? v[xx] : 0.f;
                n += take;
            }
        }
        image(y, x) = sum / static_cast<float>(n);
    }
    for (int y = 0; y < h; ++y) {
        const uint16_t* d = distance.ptr<uint16_t>(y);
        float* v = image.ptr<float>(y);
        for (int x = 0; x < w; ++x)
            if (d[x] == far)
                v[x] = insideMean;
    }
}

namespace {
// One row of a binary dilation (or erosion) with a window of 2r + 1: the max (min) of the
// row shifted by -r..r, clipped at the row's ends (outside the image counts as background for
// the dilation, as foreground for the erosion). For masks of 0 and one value that is the
// binary operation. The interior is 2r + 1 passes of a loop that vectorises (32 pixels an
// instruction), the ends running extremes. At the hand mask's radii (1-14 px on rows of
// 160-320) that halved the square morphology's time against a running count of the window's
// pixels (O(1) per pixel, but scalar and branchy).
void rowMorphology(const uint8_t* __restrict s, int w, int r, bool dilate, uint8_t* __restrict o) {
    const auto pick = [dilate](uint8_t a, uint8_t b) {
        return dilate ? std::max(a, b) : std::min(a, b);
    };
    if (w <= 2 * r + 1) { // every window clipped (narrow rows): directly
        for (int x = 0; x < w; ++x) {
            uint8_t v = s[x];
            for (int k = std::max(0, x - r); k <= std::min(w - 1, x + r); ++k)
                v = pick(v, s[k]);
            o[x] = v;
        }
        return;
    }
    // The ends: windows clipped at one side, each one pixel longer than its neighbour's.
    uint8_t acc = s[0];
    for (int k = 1; k < r; ++k)
        acc = pick(acc, s[k]);
    for (int x = 0; x < r; ++x) // [0, x + r]
        o[x] = acc = pick(acc, s[x + r]);
    acc = s[w - 1];
    for (int k = w - r; k < w - 1; ++k)
        acc = pick(acc, s[k]);
    for (int x = w - 1; x >= w - r; --x) // [x - r, w - 1]
        o[x] = acc = pick(acc, s[x - r]);
    // The interior [r, w - r): whole windows.
    std::copy(s, s + w - 2 * r, o + r);
    for (int k = -r + 1; k <= r; ++k) {
        const uint8_t* t = s + k;
        if (dilate)
            for (int x = r; x < w - r; ++x)
                o[x] = std::max(o[x], t[x]);
        else
            for (int x = r; x < w - r; ++x)
                o[x] = std::min(o[x], t[x]);
    }
}

// The column pass takes the extreme of 2r + 1 row results; Dilate is a template argument so
// that each loop is a plain max or min, which vectorises.
template <bool Dilate>
void squareMorphology(const cv::Mat1b& src, int r, cv::Mat1b& tmp, cv::Mat1b& dst) {
    const int w = src.cols;
    const int h = src.rows;
    tmp.create(h, w);
    dst.create(h, w);
    if (r <= 0) {
        if (dst.data != src.data)
            copy(src, dst);
        return;
    }
    for (int y = 0; y < h; ++y)
        rowMorphology(src.ptr<uint8_t>(y), w, r, Dilate, tmp.ptr<uint8_t>(y));
    for (int y = 0; y < h; ++y) {
        uint8_t* __restrict o = dst.ptr<uint8_t>(y);
        std::fill(o, o + w, Dilate ? uint8_t{0} : uint8_t{255});
        const int lo = std::max(0, y - r);
        const int hi = std::min(h - 1, y + r);
        for (int yy = lo; yy <= hi; ++yy) {
            const uint8_t* __restrict t = tmp.ptr<uint8_t>(yy);
            for (int x = 0; x < w; ++x)
                o[x] = Dilate ? std::max(o[x], t[x]) : std::min(o[x], t[x]);
        }
    }
}

} // namespace

void dilateSquare(const cv::Mat1b& src, int r, cv::Mat1b& tmp, cv::Mat1b& dst) {
    squareMorphology<true>(src, r, tmp, dst);
}

void erodeSquare(const cv::Mat1b& src, int r, cv::Mat1b& tmp, cv::Mat1b& dst) {
    squareMorphology<false>(src, r, tmp, dst);
}

void removeSmallComponents(cv::Mat1b& mask, int minArea, cv::Mat1b& visited,
                           std::vector<int>& stack, std::vector<int>& members) {
    if (minArea <= 1)
        return;
    const int w = mask.cols;
    visited.create(mask.size());
    fill(visited, 0);
    for (int y = 0; y < mask.rows; ++y) {
        const uint8_t* m = mask.ptr<uint8_t>(y);
        const uint8_t* v = visited.ptr<uint8_t>(y);
        for (int x = 0; x < w; ++x) {
            if (!m[x] || v[x])
                continue;
            flood(mask, visited, y * w + x, true, stack, members);
            if (static_cast<int>(members.size()) < minArea)
                for (int p : members)
                    mask(p / w, p % w) = 0;
        }
    }
}

int keepLargestComponent(cv::Mat1b& mask, cv::Mat1b& visited, std::vector<int>& stack,
                         std::vector<int>& members) {
    const int w = mask.cols;
    visited.create(mask.size());
    fill(visited, 0);
    int bestSeed = -1;
    size_t bestArea = 0;
    for (int y = 0; y < mask.rows; ++y)
        for (int x = 0; x < w; ++x) {
            if (!mask(y, x) || visited(y, x))
                continue;
            flood(mask, visited, y * w + x, true, stack, members);
            if (members.size() > bestArea) {
                bestArea = members.size();
                bestSeed = y * w + x;
            }
        }
    fill(visited, 0);
    if (bestSeed >= 0)
        flood(mask, visited, bestSeed, true, stack, members);
    for (int y = 0; y < mask.rows; ++y) {
        uint8_t* m = mask.ptr<uint8_t>(y);
        const uint8_t* v = visited.ptr<uint8_t>(y);
        for (int x = 0; x < w; ++x)
            m[x] = m[x] && v[x] ? 1 : 0;
    }
    return static_cast<int>(bestArea);
}

void fillHoles(cv::Mat1b& mask, int maxArea, cv::Mat1b& visited, std::vector<int>& stack,
               std::vector<int>& members) {
    const int w = mask.cols;
    const int h = mask.rows;
    // `inv` marks the pixels already seen: the mask itself, then each zero region as it is
    // flooded (4-connected, so that a diagonal gap in a vessel wall does not make a hole).
    cv::Mat1b& inv = visited;
    inv.create(mask.size());
    for (int y = 0; y < h; ++y) {
        const uint8_t* m = mask.ptr<uint8_t>(y);
        uint8_t* v = inv.ptr<uint8_t>(y);
        for (int x = 0; x < w; ++x)
            v[x] = m[x] ? 1 : 0;
    }
    const auto unseen = [&](int y, int x) { return inv.ptr<uint8_t>(y)[x] == 0; };
    const auto see = [&](int y, int x) { inv.ptr<uint8_t>(y)[x] = 1; };
    // The zero regions touching the border are no holes: flooded first, without a member list
    // (they are most of the image).
    for (int x = 0; x < w; ++x) {
        if (unseen(0, x))
            spanFlood(w, h, 0, x, false, stack, unseen, see);
        if (unseen(h - 1, x))
            spanFlood(w, h, h - 1, x, false, stack, unseen, see);
    }
    for (int y = 0; y < h; ++y) {
        if (unseen(y, 0))
            spanFlood(w, h, y, 0, false, stack, unseen, see);
        if (unseen(y, w - 1))
            spanFlood(w, h, y, w - 1, false, stack, unseen, see);
    }
    // What is left unseen are the holes.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!unseen(y, x))
                continue;
            members.clear();
            spanFlood(w, h, y, x, false, stack, unseen, [&](int yy, int xx) {
                see(yy, xx);
                members.push_back(yy * w + xx);
            });
            if (maxArea < 0 || static_cast<int>(members.size()) <= maxArea)
                for (int p : members)
                    mask(p / w, p % w) = 1;
        }
}

cv::Rect nonZeroBounds(const cv::Mat1b& mask) {
    int x0 = mask.cols, y0 = mask.rows, x1 = -1, y1 = -1;
    for (int y = 0; y < mask.rows; ++y) {
        const uint8_t* m = mask.ptr<uint8_t>(y);
        for (int x = 0; x < mask.cols; ++x)
            if (m[x]) {
                x0 = std::min(x0, x);
                x1 = std::max(x1, x);
                y0 = std::min(y0, y);
                y1 = y;
            }
    }
    if (x1 < 0)
        return {};
    return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

float otsuThreshold(const cv::Mat1f& image, const cv::Mat1b& mask, float* minValue) {
    float lo = 1e30f, hi = -1e30f;
    for (int y = 0; y < image.rows; ++y) {
        const float* v = image.ptr<float>(y);
        const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(y);
        for (int x = 0; x < image.cols; ++x)
            if (!m || m[x]) {
                lo = std::min(lo, v[x]);
                hi = std::max(hi, v[x]);
            }
    }
    if (minValue)
        *minValue = lo;
    if (!(hi > lo))
        return lo;
    const float toBin = 255.f / (hi - lo);
    int hist[256] = {};
    int64_t total = 0;
    for (int y = 0; y < image.rows; ++y) {
        const float* v = image.ptr<float>(y);
        const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(y);
        for (int x = 0; x < image.cols; ++x) {
            if (m && !m[x])
                continue;
            ++hist[std::clamp(static_cast<int>((v[x] - lo) * toBin + 0.5f), 0, 255)];
            ++total;
        }
    }
    double sumAll = 0;
    for (int i = 0; i < 256; ++i)
        sumAll += static_cast<double>(i) * hist[i];
    double sumB = 0, wB = 0, best = -1;
    int bestT = 0;
    for (int t = 0; t < 256; ++t) {
        wB += hist[t];
        if (wB == 0)
            continue;
        const double wF = static_cast<double>(total) - wB;
        if (wF == 0)
            break;
        sumB += static_cast<double>(t) * hist[t];
        const double mB = sumB / wB;
        const double mF = (sumAll - sumB) / wF;
        const double between = wB * wF * (mB - mF) * (mB - mF);
        if (between > best) {
            best = between;
            bestT = t;
        }
    }
    return lo + (static_cast<float>(bestT) + 0.5f) / toBin;
}

float sampleQuantile(const cv::Mat1f& image, const cv::Mat1b& mask, int step, double q,
                     bool absolute, std::vector<float>& samples) {
    samples.clear();
    step = std::max(1, step);
    for (int y = 0; y < image.rows; y += step) {
        const float* v = image.ptr<float>(y);
        const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(y);
        for (int x = (y / step) % step; x < image.cols; x += step)
            if (!m || m[x])
                samples.push_back(absolute ? std::abs(v[x]) : v[x]);
    }
    if (samples.empty())
        return 0.f;
    const size_t k =
        std::min(samples.size() - 1, static_cast<size_t>(q * static_cast<double>(samples.size())));
    std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(k),
                     samples.end());
    return samples[k];
}

void nearestSeed(cv::Mat1i& seedId, cv::Mat1f& distance) {
    const int w = seedId.cols;
    const int h = seedId.rows;
    distance.create(h, w);
    constexpr float kBig = 1e9f;
    for (int y = 0; y < h; ++y) {
        const int* s = seedId.ptr<int>(y);
        float* d = distance.ptr<float>(y);
        for (int x = 0; x < w; ++x)
            d[x] = s[x] >= 0 ? 0.f : kBig;
    }
    // A 3-4 chamfer in two raster passes; the neighbours are taken in a fixed order, so ties
    // go to the same seed on every run.
    const auto relax = [](float& d, int& s, float dn, int sn, float cost) {
        if (dn + cost < d) {
            d = dn + cost;
            s = sn;
        }
    };
    for (int y = 0; y < h; ++y) {
        float* d = distance.ptr<float>(y);
        int* s = seedId.ptr<int>(y);
        const float* du = y > 0 ? distance.ptr<float>(y - 1) : nullptr;
        const int* su = y > 0 ? seedId.ptr<int>(y - 1) : nullptr;
        for (int x = 0; x < w; ++x) {
            if (x > 0)
                relax(d[x], s[x], d[x - 1], s[x - 1], 3.f);
            if (du) {
                if (x > 0)
                    relax(d[x], s[x], du[x - 1], su[x - 1], 4.f);
                relax(d[x], s[x], du[x], su[x], 3.f);
                if (x + 1 < w)
                    relax(d[x], s[x], du[x + 1], su[x + 1], 4.f);
            }
        }
    }
    for (int y = h - 1; y >= 0; --y) {
        float* d = distance.ptr<float>(y);
        int* s = seedId.ptr<int>(y);
        const float* dd = y + 1 < h ? distance.ptr<float>(y + 1) : nullptr;
        const int* sd = y + 1 < h ? seedId.ptr<int>(y + 1) : nullptr;
        for (int x = w - 1; x >= 0; --x) {
            if (x + 1 < w)
                relax(d[x], s[x], d[x + 1], s[x + 1], 3.f);
            if (dd) {
                if (x + 1 < w)
                    relax(d[x], s[x], dd[x + 1], sd[x + 1], 4.f);
                relax(d[x], s[x], dd[x], sd[x], 3.f);
                if (x > 0)
                    relax(d[x], s[x], dd[x - 1], sd[x - 1], 4.f);
            }
        }
    }
    for (int y = 0; y < h; ++y) {
        float* d = distance.ptr<float>(y);
        for (int x = 0; x < w; ++x)
            d[x] *= 1.f / 3.f;
    }
}

void upsampleBilinear(const cv::Mat1f& src, int factor, cv::Rect roi, cv::Mat1f& dst,
                      std::vector<float>& scratch) {
    CV_Assert(!dst.empty());
    fill(dst, 0);
    roi &= cv::Rect(0, 0, dst.cols, dst.rows);
    if (roi.empty() || src.empty())
        return;
    upsampleRows(src, factor, roi, dst.size(), scratch, [&](int y, auto sample, int x0, int x1) {
        float* d = dst.ptr<float>(y);
        for (int x = x0; x < x1; ++x)
            d[x] = sample(x);
    });
}

void upsampleThreshold(const cv::Mat1f& src, int factor, cv::Rect roi, float threshold, uint8_t on,
                       cv::Mat1b& dst, std::vector<float>& scratch) {
    CV_Assert(!dst.empty());
    fill(dst, 0);
    roi &= cv::Rect(0, 0, dst.cols, dst.rows);
    if (roi.empty() || src.empty())
        return;
    const int f = factor;
    // Input pixel x samples the work image at u = (x - (f-1)/2) / f, i.e. between work pixels
    // floor(u) and floor(u)+1. Where all four work pixels around a block of input pixels are on
    // the same side of the threshold, the whole block is too (bilinear interpolation stays
    // between its corners): most blocks, filled without interpolating.
    const int sw = src.cols, sh = src.rows;
    const float half = 0.5f * static_cast<float>(f - 1);
    const auto cell = [&](int x) { // work cell index of input coordinate x (clamped)
        const float u = (static_cast<float>(x) - half) / static_cast<float>(f);
        return std::clamp(static_cast<int>(std::floor(u)), -1, sw - 1);
    };
    const auto cellY = [&](int y) {
        const float v = (static_cast<float>(y) - half) / static_cast<float>(f);
        return std::clamp(static_cast<int>(std::floor(v)), -1, sh - 1);
    };
    const auto at = [&](int j, int i) {
        return src(std::clamp(j, 0, sh - 1), std::clamp(i, 0, sw - 1)) >= threshold;
    };
    // Column runs (input columns sharing one work-column pair), found once: scratch holds the
    // start of each run and its cell, as floats (exact below 2^24).
    scratch.clear();
    for (int x = roi.x; x < roi.x + roi.width;) {
        const int i = cell(x);
        scratch.push_back(static_cast<float>(x));
        scratch.push_back(static_cast<float>(i));
        int x1 = x + 1;
        while (x1 < roi.x + roi.width && cell(x1) == i)
            ++x1;
        x = x1;
    }
    const size_t runs = scratch.size() / 2;
    // Walk the input rows in runs that share one work-row pair.
    int y = roi.y;
    while (y < roi.y + roi.height) {
        const int j = cellY(y);
        int y1 = y + 1;
        while (y1 < roi.y + roi.height && cellY(y1) == j)
            ++y1;
        for (size_t run = 0; run < runs; ++run) {
            const int x = static_cast<int>(scratch[2 * run]);
            const int i = static_cast<int>(scratch[2 * run + 1]);
            const int x1 =
                run + 1 < runs ? static_cast<int>(scratch[2 * run + 2]) : roi.x + roi.width;
            const bool a = at(j, i), b = at(j, i + 1), c = at(j + 1, i), d = at(j + 1, i + 1);
            if (a == b && b == c && c == d) {
                if (a)
                    for (int yy = y; yy < y1; ++yy)
                        std::fill(dst.ptr<uint8_t>(yy) + x, dst.ptr<uint8_t>(yy) + x1, on);
            } else {
                for (int yy = y; yy < y1; ++yy) {
                    const float v =
                        std::clamp((static_cast<float>(yy) - half) / static_cast<float>(f), 0.f,
                                   static_cast<float>(sh - 1));
                    const int j0 = std::min(static_cast<int>(v), std::max(0, sh - 2));
                    const float wy = sh > 1 ? v - static_cast<float>(j0) : 0.f;
                    const float* r0 = src.ptr<float>(j0);
                    const float* r1 = src.ptr<float>(std::min(j0 + 1, sh - 1));
                    uint8_t* o = dst.ptr<uint8_t>(yy);
                    for (int xx = x; xx < x1; ++xx) {
                        const float u =
                            std::clamp((static_cast<float>(xx) - half) / static_cast<float>(f), 0.f,
                                       static_cast<float>(sw - 1));
                        const int i0 = std::min(static_cast<int>(u), std::max(0, sw - 2));
                        const int i1 = std::min(i0 + 1, sw - 1);
                        const float wx = sw > 1 ? u - static_cast<float>(i0) : 0.f;
                        const float top = r0[i0] + wx * (r0[i1] - r0[i0]);
                        const float bot = r1[i0] + wx * (r1[i1] - r1[i0]);
                        o[xx] = top + wy * (bot - top) >= threshold ? on : 0;
                    }
                }
            }
        }
        y = y1;
    }
}

} // namespace vl::segmentation::kernels
