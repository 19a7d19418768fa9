// gray_code_decoder.h - camera images of a Gray-code sequence -> projector coordinates per pixel.
//
// Per pixel and axis: the lit mask from white/black; each bit from its positive against its
// negative image, with a reliability test relative to the pixel's own modulation (the seed
// paper's fixed Th = 50 only suits its rig); optionally Moreno & Taubin's direct/global light
// separation for pixels where scattered light dominates; the code word from the bits; and a
// sub-stripe coordinate from the positions where the pos/neg difference of the bit that flips
// between two neighbouring codes crosses zero. Those crossings sit on the true stripe boundary
// whatever the blur, the albedo or the exposure, so precision is not limited by the stripe
// width: pixels between two crossings are interpolated linearly.
//
// The decoder owns its working buffers; decoding scans of one size again allocates nothing.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/structured_light/decoded_view.h"
#include "pipeline/structured_light/gray_code_pattern.h"

namespace vl::structured_light {

struct DecoderParams {
    // A pixel is lit when white - black >= this (8-bit levels): below it, the projector's light
    // does not reach the pixel measurably (shadow, background beyond the depth of field).
    int litMinContrast = 12;
    // A lit pixel whose contrast is below this share of the highest in its 3x3 neighbourhood is
    // only partly lit (the edge of a shadow or of the projector's image): its light mixes two
    // places, so it is not decoded. 0 disables the test.
    double partialLitRatio = 0.5;
    // A bit is reliable when |pos - neg| >= max(bitMinContrast, bitRelativeContrast * Ld),
    // Ld the pixel's direct (projector) modulation: adaptive to albedo, exposure, gain and the
    // contrast loss of scattering, unlike a fixed threshold.
    int bitMinContrast = 3;
    double bitRelativeContrast = 0.12;
    // Direct/global separation (Nayar et al., as Moreno & Taubin decode): from the max and min
    // of a pixel over the high-frequency patterns, Ld = (max - min) / (1 - b) and
    // Lg = 2 (min - b max) / (1 - b^2), b the projector's black level relative to its white.
    // Where Lg > Ld a bit is taken only when it is unambiguous against those levels.
    bool separateGlobalLight = true;
    double projectorBlackLevel = 0.05;
    // Patterns used for the separation: per axis the `separationBits` finest bits, skipping the
    // `separationSkipFinest` finest (which the camera may not resolve).
    int separationBits = 3;
    int separationSkipFinest = 1;
    // Sub-stripe interpolation: crossings are looked for across gaps of up to this many
    // undecoded pixels, and two crossings bracket a pixel only if they are at most this far apart.
    int maxCrossingGapPx = 1;
    double maxStripeWidthPx = 48.0;
    // Pixels without a crossing on both sides: extrapolated from the neighbouring stripe's width
    // (within this many pixels), else given the stripe centre and not flagged precise.
    int extrapolationReachPx = 8;

    bool operator==(const DecoderParams&) const = default;
};

class GrayCodeDecoder {
public:
    GrayCodeDecoder() = default;
    // Axes as GrayCodeLayout computes them, or another scheme's (see opencv_gray_code.h).
    GrayCodeDecoder(GrayAxis columns, GrayAxis rows, const DecoderParams& params);
    GrayCodeDecoder(const GrayCodeLayout& layout, const DecoderParams& params);

    [[nodiscard]] const GrayAxis& columns() const { return columns_; }
    [[nodiscard]] const GrayAxis& rows() const { return rows_; }
    [[nodiscard]] const DecoderParams& params() const { return params_; }
    // Images expected by decode(): white, black, then per column bit pos/neg, per row bit pos/neg.
    [[nodiscard]] int patternCount() const { return 2 + 2 * (columns_.bits + rows_.bits); }

    // Decodes one view. `images` are single-channel 8-bit, all of one size, in the order of
    // GrayCodeLayout::patternAt. Errors (bad input) name the image index and the problem.
    Status decode(std::span<const cv::Mat> images, DecodedView& out);
    // Allocates and writes once every buffer a decode of images of `size` into `out` uses, so
    // that the first decode runs as fast as the later ones (see SkinScanner::prepare).
    void prepare(cv::Size size, DecodedView& out);

private:
    // The row of diffRow_ that is never written (bits are at most 15).
    static constexpr uint8_t kZeroRow = 15;
    struct GrayEntry {
        int16_t code;         // -1: not a used code
        uint16_t allowedWeak; // Gray bits that flip at its two boundaries
        uint8_t lowerRow;     // pattern index flipping at (c-1 | c), kZeroRow for none
        uint8_t upperRow;     // ... at (c | c+1)
    };
    struct AxisTables {
        std::vector<GrayEntry> byGray;     // 2^bits entries: Gray word -> the code's entry
        std::vector<uint16_t> grayToCode;  // 2^bits entries: Gray word -> code
        std::vector<uint16_t> allowedWeak; // per code: Gray bits that flip at its two boundaries
        std::vector<int8_t> lowerBit;      // per code: pattern index flipping at (c-1 | c), -1
        std::vector<int8_t> upperBit;      // per code: pattern index flipping at (c | c+1), -1
    };
    // The working arrays of one line of the sub-stripe pass (contiguous).
    struct Line {
        const int16_t* code;
        const int16_t* lower;
        const int16_t* upper;
        const int16_t* contrast;
        float* value;
        uint8_t* flags; // the precise flag is or-ed in
        int n;
        int stride; // elements between neighbours along the line
    };
    static AxisTables makeTables(const GrayAxis& axis);
    void allocate(cv::Size size, DecodedView& out);
    void decodeRow(std::span<const cv::Mat> images, int y, const uint8_t* lit);
    void decodeAxisRow(std::span<const cv::Mat> images, int y, int axis, const uint8_t* lit);
    void rejectPartlyLit(int y);
    [[nodiscard]] bool scanAlongX(int axis) const;
    void refineAxis(int axis, DecodedView& out);
    // The sub-stripe pass along y works on kBlock columns at a time, copied into a narrow
    // row-major block (each row read once, whole cache lines used) and back.
    static constexpr size_t kBlock = 16;
    template <size_t N>
    void gatherBlock(int axis, int x0, const cv::Mat& flags, size_t count = N);
    template <size_t N>
    void scatterBlock(int x0, cv::Mat& coord, cv::Mat& flags, size_t count = N);
    void refineLine(const GrayAxis& axis, const Line& line, uint8_t preciseFlag);

    GrayAxis columns_;
    GrayAxis rows_;
    DecoderParams params_;
    AxisTables tables_[2];
    bool separate_ = false; // direct/global separation in use

    // Working buffers, kept between scans (create() and resize() are no-ops on the same size).
    cv::Mat contrast_;  // CV_16S white - black
    cv::Mat code_[2];   // CV_16S code per axis, -1 = not decoded
    cv::Mat dLower_[2]; // CV_16S pos - neg of the bit that flips at the code's lower boundary
    cv::Mat dUpper_[2]; // CV_16S ... at its upper boundary
    // Per row: reliability threshold, direct and global light, max/min over the
    // high-frequency patterns, Gray word and unreliable bits.
    std::vector<int16_t> threshold_, direct_, global_, rowMax_;
    std::vector<uint8_t> lmax_, lmin_;
    std::vector<uint16_t> grayRow_, weakRow_;
    std::vector<int16_t> diffRow_; // pos - neg of every bit of the row's current axis, a zero row
    // The sub-stripe pass: crossings of one line, and a block of transposed lines.
    std::vector<float> crossPos_;
    std::vector<int> crossCode_, crossLeft_, crossRight_;
    std::vector<int16_t> blockCode_, blockLower_, blockUpper_, blockContrast_;
    std::vector<float> blockValue_;
    std::vector<uint8_t> blockFlags_;
};

} // namespace vl::structured_light
