// gray_code_decoder.cpp - decoding row by row and bit by bit with OpenCV's universal
// intrinsics (SSE2 on x86-64, NEON on the aarch64 target: -O2 does not vectorise these loops by
// itself), then the sub-stripe pass along the image direction in which each code varies.
#include "pipeline/structured_light/gray_code_decoder.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

#include <opencv2/core/hal/intrin.hpp>

namespace vl::structured_light {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// All bits of one axis of one row: per bit k (0 the most significant), gray = gray << 1 | bit,
// weak = weak << 1 | (bit unreliable). The bit is pos > neg, unreliable when
// |pos - neg| < thr. Where scattered light dominates (Lg > Ld, Moreno & Taubin) the bit is 1 if
// pos >= Lg and neg <= Ld, 0 if pos <= Ld and neg >= Lg, and unreliable otherwise.
// Also keeps pos - neg of bit k in diff + k * stride, for the sub-stripe pass. Pixel by pixel
// block, all bits at once: the words and the levels stay in registers.
void accumulateAxis(const uint8_t* const* pos, const uint8_t* const* neg, int bits,
                    const int16_t* thr, const int16_t* ld, const int16_t* lg, bool separate,
                    uint16_t* gray, uint16_t* weak, int16_t* diff, size_t stride, int width) {
    int x = 0;
#if CV_SIMD128
    using namespace cv;
    const v_int16x8 zero = v_setzero_s16();
    for (; x + 16 <= width; x += 16) {
        v_uint16x8 g[2] = {v_setzero_u16(), v_setzero_u16()};
        v_uint16x8 wk[2] = {v_setzero_u16(), v_setzero_u16()};
        const v_int16x8 t[2] = {v_load(thr + x), v_load(thr + x + 8)};
        v_int16x8 direct[2] = {zero, zero}, global[2] = {zero, zero}, dominated[2] = {zero, zero};
        if (separate)
            for (int h = 0; h < 2; ++h) {
                direct[h] = v_load(ld + x + 8 * h);
                global[h] = v_load(lg + x + 8 * h);
                dominated[h] = global[h] > direct[h];
            }
        // A mask is 0 or all ones: word << 1 minus the mask (wrapping) appends its bit.
        const auto append = [](v_uint16x8& word, const v_int16x8& mask) {
            word = v_sub_wrap(word << 1, v_reinterpret_as_u16(mask));
        };
        const auto bitsOf = [&](auto withSeparation) {
            for (int k = 0; k < bits; ++k) {
                v_uint16x8 pu[2], qu[2];
                v_expand(v_load(pos[k] + x), pu[0], pu[1]);
                v_expand(v_load(neg[k] + x), qu[0], qu[1]);
                int16_t* dk = diff + static_cast<size_t>(k) * stride + x;
                for (int h = 0; h < 2; ++h) {
                    const v_int16x8 ps = v_reinterpret_as_s16(pu[h]);
                    const v_int16x8 qs = v_reinterpret_as_s16(qu[h]);
                    const v_int16x8 d = ps - qs;
                    v_store(dk + 8 * h, d);
                    v_int16x8 bitMask = d > zero;
                    v_int16x8 weakMask = v_reinterpret_as_s16(v_abs(d)) < t[h];
                    if constexpr (decltype(withSeparation)::value) {
                        const v_int16x8 isOne = (ps >= global[h]) & (qs <= direct[h]);
                        const v_int16x8 isZero = (ps <= direct[h]) & (qs >= global[h]);
                        bitMask = v_select(dominated[h], isOne, bitMask);
                        weakMask = v_select(dominated[h], ~(isOne ^ isZero), weakMask);
                    }
                    append(g[h], bitMask);
                    append(wk[h], weakMask);
                }
            }
        };
        // Most blocks have no pixel where scattered light dominates: the plain test does.
        if (separate && v_check_any(dominated[0] | dominated[1]))
            bitsOf(std::true_type{});
        else
            bitsOf(std::false_type{});
        v_store(gray + x, g[0]);
        v_store(gray + x + 8, g[1]);
        v_store(weak + x, wk[0]);
        v_store(weak + x + 8, wk[1]);
    }
#endif
    for (; x < width; ++x) {
        unsigned gw = 0, ww = 0;
        for (int k = 0; k < bits; ++k) {
            const int pi = pos[k][x], qi = neg[k][x], d = pi - qi;
            diff[static_cast<size_t>(k) * stride + static_cast<size_t>(x)] =
                static_cast<int16_t>(d);
            bool bit = d > 0;
            bool unreliable = std::abs(d) < thr[x];
            if (separate && lg[x] > ld[x]) {
                const bool isOne = pi >= lg[x] && qi <= ld[x];
                const bool isZero = pi <= ld[x] && qi >= lg[x];
                bit = isOne;
                unreliable = isOne == isZero;
            }
            gw = (gw << 1) | (bit ? 1u : 0u);
            ww = (ww << 1) | (unreliable ? 1u : 0u);
        }
        gray[x] = static_cast<uint16_t>(gw);
        weak[x] = static_cast<uint16_t>(ww);
    }
}

// lmax = max(lmax, p, q), lmin = min(lmin, p, q).
void maxMinRow(const uint8_t* p, const uint8_t* q, uint8_t* lmax, uint8_t* lmin, int width) {
    int x = 0;
#if CV_SIMD128
    using namespace cv;
    for (; x + 16 <= width; x += 16) {
        const v_uint8x16 a = v_load(p + x), b = v_load(q + x);
        v_store(lmax + x, v_max(v_load(lmax + x), v_max(a, b)));
        v_store(lmin + x, v_min(v_load(lmin + x), v_min(a, b)));
    }
#endif
    for (; x < width; ++x) {
        lmax[x] = std::max({lmax[x], p[x], q[x]});
        lmin[x] = std::min({lmin[x], p[x], q[x]});
    }
}

// Fixed-point factors (x 512) of the light levels computed from lmax and lmin.
struct LevelFactors {
    int16_t relative;             // bitRelativeContrast
    int16_t direct;               // 1 / (1 - b)
    int16_t globalMin, globalMax; // 2 / (1 - b^2) and b * 2 / (1 - b^2)
    int16_t minThreshold;
};

// thr = max(min, rel * (lmax - lmin)), Ld = (lmax - lmin) / (1 - b),
// Lg = max(0, 2 (lmin - b lmax) / (1 - b^2)); products as (a * 128) * (f * 512) >> 16.
void levelsRow(const uint8_t* lmax, const uint8_t* lmin, const LevelFactors& f, int16_t* thr,
               int16_t* ld, int16_t* lg, int width) {
    int x = 0;
#if CV_SIMD128
    using namespace cv;
    const v_int16x8 rel = v_setall_s16(f.relative), kd = v_setall_s16(f.direct);
    const v_int16x8 kgMin = v_setall_s16(f.globalMin), kgMax = v_setall_s16(f.globalMax);
    const v_int16x8 minThr = v_setall_s16(f.minThreshold), zero = v_setzero_s16();
    const auto half = [&](const v_uint16x8& hi, const v_uint16x8& lo, int at) {
        const v_int16x8 h = v_reinterpret_as_s16(hi) << 7, l = v_reinterpret_as_s16(lo) << 7;
        const v_int16x8 m = h - l;
        v_store(thr + at, v_max(minThr, v_mul_hi(m, rel)));
        v_store(ld + at, v_mul_hi(m, kd));
        v_store(lg + at, v_max(zero, v_mul_hi(l, kgMin) - v_mul_hi(h, kgMax)));
    };
    for (; x + 16 <= width; x += 16) {
        v_uint16x8 h0, h1, l0, l1;
        v_expand(v_load(lmax + x), h0, h1);
        v_expand(v_load(lmin + x), l0, l1);
        half(h0, l0, x);
        half(h1, l1, x + 8);
    }
#endif
    for (; x < width; ++x) {
        const int h = lmax[x] << 7, l = lmin[x] << 7, m = h - l;
        thr[x] = static_cast<int16_t>(std::max<int>(f.minThreshold, (m * f.relative) >> 16));
        ld[x] = static_cast<int16_t>((m * f.direct) >> 16);
        lg[x] = static_cast<int16_t>(
            std::max(0, ((l * f.globalMin) >> 16) - ((h * f.globalMax) >> 16)));
    }
}

// contrast = white - black, lit = 255 where contrast >= litMin.
void contrastRow(const uint8_t* white, const uint8_t* black, int litMin, int16_t* contrast,
                 uint8_t* lit, int width) {
    int x = 0;
#if CV_SIMD128
    using namespace cv;
    const v_int16x8 minC = v_setall_s16(static_cast<int16_t>(litMin));
    for (; x + 16 <= width; x += 16) {
        v_uint16x8 w0, w1, b0, b1;
        v_expand(v_load(white + x), w0, w1);
        v_expand(v_load(black + x), b0, b1);
        const v_int16x8 c0 = v_reinterpret_as_s16(w0) - v_reinterpret_as_s16(b0);
        const v_int16x8 c1 = v_reinterpret_as_s16(w1) - v_reinterpret_as_s16(b1);
        v_store(contrast + x, c0);
        v_store(contrast + x + 8, c1);
        v_store(lit + x,
                v_pack(v_reinterpret_as_u16(c0 >= minC), v_reinterpret_as_u16(c1 >= minC)));
    }
#endif
    for (; x < width; ++x) {
        const int c = white[x] - black[x];
        contrast[x] = static_cast<int16_t>(c);
        lit[x] = c >= litMin ? 255 : 0;
    }
}

// out = max(a, b, c) elementwise.
void max3Rows(const int16_t* a, const int16_t* b, const int16_t* c, int16_t* out, int width) {
    int x = 0;
#if CV_SIMD128
    using namespace cv;
    for (; x + 8 <= width; x += 8)
        v_store(out + x, v_max(v_load(a + x), v_max(v_load(b + x), v_load(c + x))));
#endif
    for (; x < width; ++x)
        out[x] = std::max({a[x], b[x], c[x]});
}

int16_t fixed9(double v) {
    return static_cast<int16_t>(std::clamp(v * 512.0 + 0.5, 0.0, 32767.0));
}

} // namespace

GrayCodeDecoder::GrayCodeDecoder(GrayAxis columns, GrayAxis rows, const DecoderParams& params)
    : columns_(columns)
    , rows_(rows)
    , params_(params) {
    tables_[0] = makeTables(columns_);
    tables_[1] = makeTables(rows_);
    // The separation needs at least one high-frequency pattern on each axis.
    const auto hasSeparationBits = [&](const GrayAxis& a) {
        return a.bits - 1 - std::max(0, params_.separationSkipFinest) >= 0;
    };
    separate_ = params_.separateGlobalLight && params_.separationBits > 0 &&
                hasSeparationBits(columns_) && hasSeparationBits(rows_);
}

GrayCodeDecoder::GrayCodeDecoder(const GrayCodeLayout& layout, const DecoderParams& params)
    : GrayCodeDecoder(layout.columns(), layout.rows(), params) {}

GrayCodeDecoder::AxisTables GrayCodeDecoder::makeTables(const GrayAxis& axis) {
    AxisTables t;
    if (axis.bits <= 0 || axis.bits > 15)
        return t;
    const size_t n = size_t{1} << axis.bits;
    t.grayToCode.resize(n);
    t.allowedWeak.assign(n, 0);
    t.lowerBit.assign(n, -1);
    t.upperBit.assign(n, -1);
    const auto patternOf = [&](uint32_t flip) {
        return static_cast<int8_t>(axis.bits - std::bit_width(flip)); // k = 0 is the MSB
    };
    for (uint32_t c = 0; c < n; ++c) {
        t.grayToCode[GrayAxis::toGray(c)] = static_cast<uint16_t>(c);
        // Only boundaries between two codes the projector shows can be seen as crossings.
        const int code = static_cast<int>(c);
        if (!axis.isUsedCode(code))
            continue;
        if (axis.isUsedCode(code - 1)) {
            const uint32_t flip = GrayAxis::toGray(c) ^ GrayAxis::toGray(c - 1);
            t.lowerBit[c] = patternOf(flip);
            t.allowedWeak[c] = static_cast<uint16_t>(t.allowedWeak[c] | flip);
        }
        if (axis.isUsedCode(code + 1)) {
            const uint32_t flip = GrayAxis::toGray(c) ^ GrayAxis::toGray(c + 1);
            t.upperBit[c] = patternOf(flip);
            t.allowedWeak[c] = static_cast<uint16_t>(t.allowedWeak[c] | flip);
        }
    }
    // The same per Gray word, in one load: the code (-1 outside the used codes) and the rows of
    // diffRow_ holding the boundaries' pos - neg (kZeroRow where there is no boundary).
    t.byGray.assign(n, GrayEntry{-1, 0, kZeroRow, kZeroRow});
    for (uint32_t c = 0; c < n; ++c) {
        const int code = static_cast<int>(c);
        if (code < axis.shift || code > axis.shift + axis.codes - 1)
            continue;
        GrayEntry& e = t.byGray[GrayAxis::toGray(c)];
        e.code = static_cast<int16_t>(code);
        e.allowedWeak = t.allowedWeak[c];
        e.lowerRow = t.lowerBit[c] < 0 ? kZeroRow : static_cast<uint8_t>(t.lowerBit[c]);
        e.upperRow = t.upperBit[c] < 0 ? kZeroRow : static_cast<uint8_t>(t.upperBit[c]);
    }
    return t;
}

void GrayCodeDecoder::allocate(cv::Size size, DecodedView& out) {
    contrast_.create(size, CV_16SC1);
    out.lit.create(size, CV_8UC1);
    for (int a = 0; a < 2; ++a) {
        code_[a].create(size, CV_16SC1);
        dLower_[a].create(size, CV_16SC1);
        dUpper_[a].create(size, CV_16SC1);
    }
    const auto width = static_cast<size_t>(size.width);
    threshold_.resize(width);
    direct_.resize(width);
    global_.resize(width);
    lmax_.resize(width);
    lmin_.resize(width);
    grayRow_.resize(width);
    weakRow_.resize(width);
    diffRow_.assign(width * (kZeroRow + size_t{1}), int16_t{0}); // (kZeroRow stays zero)
    const auto longest = static_cast<size_t>(std::max(size.width, size.height));
    crossPos_.resize(longest);
    crossCode_.resize(longest);
    crossLeft_.resize(longest);
    crossRight_.resize(longest);
    const size_t block = kBlock * static_cast<size_t>(size.height);
    // (rows of kBlock elements; the last block of a line may be narrower)
    blockCode_.resize(block);
    blockLower_.resize(block);
    blockUpper_.resize(block);
    blockContrast_.resize(block);
    blockValue_.resize(block);
    blockFlags_.resize(block);
    rowMax_.resize(width);
    out.u.create(size, CV_32FC1);
    out.v.create(size, CV_32FC1);
    out.cell.create(size, CV_32SC1);
    out.flags.create(size, CV_8UC1);
}

void GrayCodeDecoder::prepare(cv::Size size, DecodedView& out) {
    allocate(size, out);
    // Write every page once: the kernel maps a fresh page at its first write, and on this
    // class of machine that costs as much as the decoding itself (a cold scan 3x a warm one).
    const auto touch = [](cv::Mat& m) { m.setTo(cv::Scalar::all(0)); };
    for (cv::Mat* m : {&contrast_, &out.lit, &out.u, &out.v, &out.cell, &out.flags})
        touch(*m);
    for (int a = 0; a < 2; ++a)
        for (cv::Mat* m : {&code_[a], &dLower_[a], &dUpper_[a]})
            touch(*m);
}

Status GrayCodeDecoder::decode(std::span<const cv::Mat> images, DecodedView& out) {
    if (columns_.bits <= 0 || rows_.bits <= 0 || columns_.bits > 15 || rows_.bits > 15)
        return Error::badInput("decoder: axes with 1 .. 15 bits expected");
    if (static_cast<int>(images.size()) != patternCount())
        return Error::badInput("decoder: " + std::to_string(images.size()) +
                               " images, the pattern set has " + std::to_string(patternCount()));
    const cv::Size size = images[0].size();
    for (size_t i = 0; i < images.size(); ++i) {
        if (images[i].type() != CV_8UC1)
            return Error::badInput("decoder: image " + std::to_string(i) +
                                   " is not single-channel 8-bit");
        if (images[i].size() != size)
            return Error::badInput("decoder: image " + std::to_string(i) + " is " +
                                   std::to_string(images[i].cols) + "x" +
                                   std::to_string(images[i].rows) + ", image 0 is " +
                                   std::to_string(size.width) + "x" + std::to_string(size.height));
    }
    if (size.width < 2 || size.height < 2)
        return Error::badInput("decoder: images smaller than 2x2");

    allocate(size, out);

    for (int y = 0; y < size.height; ++y) {
        uint8_t* lit = out.lit.ptr<uint8_t>(y);
        const uint8_t* white = images[0].ptr<uint8_t>(y);
        const uint8_t* black = images[1].ptr<uint8_t>(y);
        int16_t* contrast = contrast_.ptr<int16_t>(y);
        contrastRow(white, black, params_.litMinContrast, contrast, lit, size.width);
        decodeRow(images, y, lit);
        if (y > 0)
            rejectPartlyLit(y - 1); // needs the contrast of the row below
    }
    rejectPartlyLit(size.height - 1);

    for (int y = 0; y < size.height; ++y) // (cv::Mat::setTo allocates a scratch buffer)
        std::memset(out.flags.ptr<uint8_t>(y), 0, static_cast<size_t>(size.width));
    refineAxis(0, out);
    refineAxis(1, out);

    // Code-word combination: a pixel is decoded when both axes are.
    DecodeStats stats;
    const int columnCodes = columns_.codes;
    constexpr uint8_t kBothPrecise = DecodedView::kUPrecise | DecodedView::kVPrecise;
    for (int y = 0; y < size.height; ++y) {
        const int16_t* cc = code_[0].ptr<int16_t>(y);
        const int16_t* rc = code_[1].ptr<int16_t>(y);
        const uint8_t* lit = out.lit.ptr<uint8_t>(y);
        float* u = out.u.ptr<float>(y);
        float* v = out.v.ptr<float>(y);
        int32_t* cell = out.cell.ptr<int32_t>(y);
        uint8_t* flags = out.flags.ptr<uint8_t>(y);
        for (int x = 0; x < size.width; ++x) {
            stats.litPixels += lit[x] != 0;
            if (cc[x] < 0 || rc[x] < 0) {
                u[x] = v[x] = kNaN;
                cell[x] = -1;
                flags[x] = 0;
                continue;
            }
            cell[x] = (rc[x] - rows_.shift) * columnCodes + (cc[x] - columns_.shift);
            flags[x] |= DecodedView::kDecoded;
            ++stats.decodedPixels;
            stats.precisePixels += (flags[x] & kBothPrecise) == kBothPrecise;
        }
    }
    out.stats = stats;
    return {};
}

void GrayCodeDecoder::decodeRow(std::span<const cv::Mat> images, int y, const uint8_t* lit) {
    const int width = images[0].cols;
    const double b = std::clamp(params_.projectorBlackLevel, 0.0, 0.9);
    const bool separate = separate_;
    LevelFactors f{};
    f.relative = fixed9(params_.bitRelativeContrast);
    f.direct = fixed9(1.0 / (1.0 - b));
    f.globalMin = fixed9(2.0 / (1.0 - b * b));
    f.globalMax = fixed9(b * 2.0 / (1.0 - b * b));
    f.minThreshold = static_cast<int16_t>(std::clamp(params_.bitMinContrast, 0, 255));
    if (separate) {
        // The pixel's modulation under high-frequency patterns: Lmax - Lmin = (1 - b) Ld.
        std::fill(lmax_.begin(), lmax_.end(), uint8_t{0});
        std::fill(lmin_.begin(), lmin_.end(), uint8_t{255});
        for (int axis = 0; axis < 2; ++axis) {
            const GrayAxis& ax = axis == 0 ? columns_ : rows_;
            const int base = axis == 0 ? 2 : 2 + 2 * columns_.bits;
            const int last = ax.bits - 1 - std::max(0, params_.separationSkipFinest);
            const int first = std::max(0, last - params_.separationBits + 1);
            for (int k = first; k <= last; ++k)
                maxMinRow(images[static_cast<size_t>(base + 2 * k)].ptr<uint8_t>(y),
                          images[static_cast<size_t>(base + 2 * k + 1)].ptr<uint8_t>(y),
                          lmax_.data(), lmin_.data(), width);
        }
        levelsRow(lmax_.data(), lmin_.data(), f, threshold_.data(), direct_.data(), global_.data(),
                  width);
    } else {
        // Without the separation the modulation is white - black.
        levelsRow(images[0].ptr<uint8_t>(y), images[1].ptr<uint8_t>(y), f, threshold_.data(),
                  direct_.data(), global_.data(), width);
    }
    decodeAxisRow(images, y, 0, lit);
    decodeAxisRow(images, y, 1, lit);
}

void GrayCodeDecoder::decodeAxisRow(std::span<const cv::Mat> images, int y, int axis,
                                    const uint8_t* lit) {
    const GrayAxis& ax = axis == 0 ? columns_ : rows_;
    const AxisTables& tab = tables_[axis];
    const int base = axis == 0 ? 2 : 2 + 2 * columns_.bits;
    const int width = images[0].cols;
    uint16_t* gray = grayRow_.data();
    uint16_t* weak = weakRow_.data();
    const auto w = static_cast<size_t>(width);
    const uint8_t* pos[16];
    const uint8_t* neg[16];
    for (int k = 0; k < ax.bits; ++k) {
        pos[k] = images[static_cast<size_t>(base + 2 * k)].ptr<uint8_t>(y);
        neg[k] = images[static_cast<size_t>(base + 2 * k + 1)].ptr<uint8_t>(y);
    }
    accumulateAxis(pos, neg, ax.bits, threshold_.data(), direct_.data(), global_.data(), separate_,
                   gray, weak, diffRow_.data(), w, width);
    // Row kZeroRow of diffRow_ stays zero: the difference of a boundary the code does not have.
    const int16_t* diff = diffRow_.data();

    int16_t* code = code_[axis].ptr<int16_t>(y);
    int16_t* dLo = dLower_[axis].ptr<int16_t>(y);
    int16_t* dHi = dUpper_[axis].ptr<int16_t>(y);
    const GrayEntry* byGray = tab.byGray.data();
    for (int x = 0; x < width; ++x) {
        const GrayEntry e = byGray[gray[x]];
        // A weak bit is fine only where the pixel may lie on a boundary that this bit makes:
        // there the pos/neg difference goes through zero by nature.
        if (!lit[x] || e.code < 0 || (weak[x] & ~e.allowedWeak)) {
            code[x] = -1;
            continue;
        }
        code[x] = e.code;
        dLo[x] = diff[static_cast<size_t>(e.lowerRow) * w + static_cast<size_t>(x)];
        dHi[x] = diff[static_cast<size_t>(e.upperRow) * w + static_cast<size_t>(x)];
    }
}

void GrayCodeDecoder::rejectPartlyLit(int y) {
    if (params_.partialLitRatio <= 0.0)
        return;
    const int width = contrast_.cols, height = contrast_.rows;
    const int16_t* r1 = contrast_.ptr<int16_t>(y);
    int16_t* m = rowMax_.data();
    max3Rows(contrast_.ptr<int16_t>(std::max(0, y - 1)), r1,
             contrast_.ptr<int16_t>(std::min(height - 1, y + 1)), m, width);
    int16_t* cc = code_[0].ptr<int16_t>(y);
    int16_t* rc = code_[1].ptr<int16_t>(y);
    // contrast < ratio * max  <=>  contrast * 256 < ratio256 * max (no division, no float)
    const int ratio = static_cast<int>(std::lround(std::min(1.0, params_.partialLitRatio) * 256));
    for (int x = 0; x < width; ++x) {
        if (cc[x] < 0 && rc[x] < 0)
            continue;
        const int16_t mx = std::max({m[std::max(0, x - 1)], m[x], m[std::min(width - 1, x + 1)]});
        if (r1[x] * 256 < ratio * mx)
            cc[x] = rc[x] = -1;
    }
}

bool GrayCodeDecoder::scanAlongX(int axis) const {
    // The sub-stripe pass walks the image direction the code changes most along; sample a few
    // rows and count code changes between neighbours.
    const cv::Mat& code = code_[axis];
    long alongX = 0, alongY = 0;
    const int step = std::max(1, std::min(code.rows, code.cols) / 64);
    for (int y = 0; y + 1 < code.rows; y += step) {
        const int16_t* c0 = code.ptr<int16_t>(y);
        const int16_t* c1 = code.ptr<int16_t>(y + 1);
        for (int x = 0; x + 1 < code.cols; ++x) {
            if (c0[x] >= 0 && c0[x + 1] >= 0)
                alongX += c0[x] != c0[x + 1];
            if (c0[x] >= 0 && c1[x] >= 0)
                alongY += c0[x] != c1[x];
        }
    }
    if (alongX == alongY)
        return axis == 0; // no evidence: columns change along x in a conventional rig
    return alongX > alongY;
}

void GrayCodeDecoder::refineAxis(int axis, DecodedView& out) {
    const GrayAxis& ax = axis == 0 ? columns_ : rows_;
    cv::Mat& coord = axis == 0 ? out.u : out.v;
    const uint8_t flag = axis == 0 ? DecodedView::kUPrecise : DecodedView::kVPrecise;
    const int width = coord.cols, height = coord.rows;
    if (scanAlongX(axis)) {
        for (int y = 0; y < height; ++y)
            refineLine(ax,
                       {code_[axis].ptr<int16_t>(y), dLower_[axis].ptr<int16_t>(y),
                        dUpper_[axis].ptr<int16_t>(y), contrast_.ptr<int16_t>(y),
                        coord.ptr<float>(y), out.flags.ptr<uint8_t>(y), width, 1},
                       flag);
        return;
    }
    // Along y: copy kBlock columns at a time into a narrow row-major block (each image row is
    // read once and whole cache lines are used), refine its columns, copy the results back.
    for (int x0 = 0; x0 < width; x0 += static_cast<int>(kBlock)) {
        const auto nb = std::min(kBlock, static_cast<size_t>(width - x0));
        // Full blocks copy a compile-time size (a few vector moves, no memcpy calls).
        if (nb == kBlock)
            gatherBlock<kBlock>(axis, x0, out.flags);
        else
            gatherBlock<0>(axis, x0, out.flags, nb);
        for (size_t i = 0; i < nb; ++i)
            refineLine(ax,
                       {&blockCode_[i], &blockLower_[i], &blockUpper_[i], &blockContrast_[i],
                        &blockValue_[i], &blockFlags_[i], height, static_cast<int>(kBlock)},
                       flag);
        if (nb == kBlock)
            scatterBlock<kBlock>(x0, coord, out.flags);
        else
            scatterBlock<0>(x0, coord, out.flags, nb);
    }
}

template <size_t N>
void GrayCodeDecoder::gatherBlock(int axis, int x0, const cv::Mat& flags, size_t count) {
    // With N > 0 every size is a constant: memcpy becomes a couple of vector moves.
    const size_t n = N ? N : count;
    for (int y = 0; y < contrast_.rows; ++y) {
        const size_t at = static_cast<size_t>(y) * kBlock;
        std::memcpy(&blockCode_[at], code_[axis].ptr<int16_t>(y) + x0, n * sizeof(int16_t));
        std::memcpy(&blockLower_[at], dLower_[axis].ptr<int16_t>(y) + x0, n * sizeof(int16_t));
        std::memcpy(&blockUpper_[at], dUpper_[axis].ptr<int16_t>(y) + x0, n * sizeof(int16_t));
        std::memcpy(&blockContrast_[at], contrast_.ptr<int16_t>(y) + x0, n * sizeof(int16_t));
        std::memcpy(&blockFlags_[at], flags.ptr<uint8_t>(y) + x0, n);
    }
}

template <size_t N>
void GrayCodeDecoder::scatterBlock(int x0, cv::Mat& coord, cv::Mat& flags, size_t count) {
    const size_t n = N ? N : count;
    for (int y = 0; y < coord.rows; ++y) {
        const size_t at = static_cast<size_t>(y) * kBlock;
        std::memcpy(coord.ptr<float>(y) + x0, &blockValue_[at], n * sizeof(float));
        std::memcpy(flags.ptr<uint8_t>(y) + x0, &blockFlags_[at], n);
    }
}

void GrayCodeDecoder::refineLine(const GrayAxis& ax, const Line& line, uint8_t preciseFlag) {
    const int n = line.n;
    const auto st = static_cast<ptrdiff_t>(line.stride);
    const int16_t* code = line.code;
    const int mu = ax.pixelsPerCode;
    const auto muF = static_cast<float>(mu);
    const int gap = std::max(0, params_.maxCrossingGapPx);

    // Pass 1: the zero crossings of the bit that flips between neighbouring codes. A crossing
    // is kept as the code above it (its edge is that code's lower stripe edge).
    int crossings = 0;
    for (int t = 0; t + 1 < n; ++t) {
        const int a = code[t * st];
        if (a < 0 || a == code[(t + 1) * st])
            continue;
        int t2 = t + 1;
        while (t2 < n - 1 && t2 < t + 1 + gap && code[t2 * st] < 0)
            ++t2;
        const int b = code[t2 * st];
        if (b < 0 || (b != a + 1 && b != a - 1))
            continue;
        // Normalised by each pixel's white-black contrast, so that an albedo change between
        // the two pixels does not move the crossing: na = Da / Ca, nb = Db / Cb, and the
        // crossing is at na / (na - nb) = Da Cb / (Da Cb - Db Ca).
        const int ca = std::max<int>(1, line.contrast[t * st]);
        const int cb = std::max<int>(1, line.contrast[t2 * st]);
        const int da = b > a ? line.upper[t * st] : line.lower[t * st];
        const int db = b > a ? line.lower[t2 * st] : line.upper[t2 * st];
        const int pa = da * cb, pb = db * ca;
        if ((pa > 0) == (pb > 0) || pa == 0 || pb == 0)
            continue; // no sign change (a weak bit went the wrong way): no reliable crossing
        const auto i = static_cast<size_t>(crossings++);
        crossPos_[i] =
            static_cast<float>(t) + static_cast<float>((t2 - t) * pa) / static_cast<float>(pa - pb);
        crossCode_[i] = std::max(a, b);
        crossLeft_[i] = t;
        crossRight_[i] = t2;
    }

    const auto edgeOf = [&](int upperCode) {
        return static_cast<float>((upperCode - ax.shift) * mu) - 0.5f;
    };
    // One boundary only: extrapolate with the width of the neighbouring stripe. Pixels whose
    // guess falls outside their own stripe (partly lit, at a shadow or at the projector's
    // edge) keep the stripe centre and are not precise.
    const auto maxWidth = static_cast<float>(params_.maxStripeWidthPx);
    const auto reach = static_cast<float>(params_.extrapolationReachPx);
    const auto extrapolate = [&](int t, int c, int left, int right, float& value) {
        const auto tf = static_cast<float>(t);
        for (const int side : {0, 1}) {
            const int i = side == 0 ? left : right;
            const int j = side == 0 ? left - 1 : right + 1;
            if (i < 0 || i >= crossings || j < 0 || j >= crossings)
                continue;
            const int ci = crossCode_[static_cast<size_t>(i)];
            const int cj = crossCode_[static_cast<size_t>(j)];
            if ((ci != c && ci != c + 1) || (cj != ci + 1 && cj != ci - 1))
                continue;
            const float s = crossPos_[static_cast<size_t>(i)];
            const float sj = crossPos_[static_cast<size_t>(j)];
            if (std::abs(tf - s) > reach || std::abs(s - sj) > maxWidth)
                continue;
            const float e = edgeOf(ci);
            const float guess = e + (tf - s) * static_cast<float>((ci - cj) * mu) / (s - sj);
            const float lo = edgeOf(c), hi = lo + muF, slack = 0.25f * muF;
            if (guess < lo - slack || guess > hi + slack)
                continue;
            value = std::clamp(guess, lo, hi);
            return true;
        }
        return false;
    };

    // Pass 2: the pixels between two consecutive crossings, interpolated when the two are the
    // boundaries of the pixel's own stripe.
    for (int seg = 0; seg <= crossings; ++seg) {
        const int left = seg - 1, right = seg < crossings ? seg : -1;
        const int t0 = left >= 0 ? crossRight_[static_cast<size_t>(left)] : 0;
        const int t1 = right >= 0 ? crossLeft_[static_cast<size_t>(right)] : n - 1;
        int stripe = -1;
        float sl = 0, el = 0, slope = 0;
        if (left >= 0 && right >= 0) {
            const int cl = crossCode_[static_cast<size_t>(left)];
            const int cr = crossCode_[static_cast<size_t>(right)];
            sl = crossPos_[static_cast<size_t>(left)];
            const float sr = crossPos_[static_cast<size_t>(right)];
            if ((cr == cl + 1 || cr == cl - 1) && sr > sl && sr - sl <= maxWidth) {
                stripe = std::min(cl, cr);
                el = edgeOf(cl);
                slope = static_cast<float>((cr - cl) * mu) / (sr - sl);
            }
        }
        for (int t = t0; t <= t1; ++t) {
            const int c = code[t * st];
            if (c < 0)
                continue;
            float value;
            bool precise = true;
            if (c == stripe) {
                value = el + (static_cast<float>(t) - sl) * slope;
            } else {
                value = static_cast<float>(ax.coordinateOf(c));
                precise = extrapolate(t, c, left, right, value);
            }
            line.value[t * st] = value;
            if (precise)
                line.flags[t * st] = static_cast<uint8_t>(line.flags[t * st] | preciseFlag);
        }
    }
}

} // namespace vl::structured_light
