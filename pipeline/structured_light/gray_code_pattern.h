// gray_code_pattern.h - the Gray-code pattern set of shared/spec/capture-format.md.
//
// For one axis of projector dimension D with mu projector pixels per code:
//   C = ceil(D / mu) codes, n = ceil(log2 C) bits, shift ps = floor((2^n - C) / 2),
//   code c(j) = floor(j / mu) + ps, Gray g = c ^ (c >> 1),
//   pattern k (k = 0 is the most significant bit) is white where bit (n-1-k) of g is 1,
//   decoded coordinate = (c - ps) * mu + (mu - 1) / 2.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace vl::structured_light {

struct GrayAxis {
    int dimension = 0;     // projector width (columns) or height (rows), pixels
    int pixelsPerCode = 1; // mu
    int codes = 0;         // C
    int bits = 0;          // n
    int shift = 0;         // ps

    static GrayAxis make(int dimension, int pixelsPerCode);

    [[nodiscard]] int codeOf(int projectorPixel) const {
        return projectorPixel / pixelsPerCode + shift;
    }
    [[nodiscard]] static uint32_t toGray(uint32_t code) { return code ^ (code >> 1); }
    [[nodiscard]] static uint32_t fromGray(uint32_t gray);
    // Is projector pixel j white in pattern k (k = 0 the most significant bit)?
    [[nodiscard]] bool isWhite(int projectorPixel, int k) const {
        return ((toGray(static_cast<uint32_t>(codeOf(projectorPixel))) >> (bits - 1 - k)) & 1u) !=
               0;
    }
    // Is this decoded code one that the projector actually shows?
    [[nodiscard]] bool isUsedCode(int code) const { return code >= shift && code < shift + codes; }
    // Projector coordinate of the centre of the stripe of a decoded code.
    [[nodiscard]] double coordinateOf(int code) const {
        return (code - shift) * pixelsPerCode + (pixelsPerCode - 1) / 2.0;
    }
};

// One image of the sequence: white, black, or bit k of an axis, positive or negative.
struct PatternId {
    enum class Kind { White, Black, Column, Row };
    Kind kind = Kind::White;
    int bit = 0;
    bool positive = true;

    // File stem as in the spec: "white", "black", "col_03_pos", "row_10_neg".
    [[nodiscard]] std::string stem() const;
    static std::optional<PatternId> fromStem(const std::string& stem);
    bool operator==(const PatternId&) const = default;
};

// The whole pattern set for a projector size and stripe width.
class GrayCodeLayout {
public:
    GrayCodeLayout() = default;
    GrayCodeLayout(cv::Size projectorSize, int pixelsPerCode);

    [[nodiscard]] cv::Size projectorSize() const { return size_; }
    [[nodiscard]] int pixelsPerCode() const { return columns_.pixelsPerCode; }
    [[nodiscard]] const GrayAxis& columns() const { return columns_; }
    [[nodiscard]] const GrayAxis& rows() const { return rows_; }

    // The acquisition sequence: white, black, col 0 pos, col 0 neg, ..., row n-1 neg.
    [[nodiscard]] int patternCount() const { return 2 + 2 * (columns_.bits + rows_.bits); }
    [[nodiscard]] PatternId patternAt(int index) const;

    // Renders a pattern at projector resolution into an 8-bit image (reallocated only if the
    // size or type differs).
    void render(const PatternId& id, cv::Mat& out) const;

private:
    cv::Size size_;
    GrayAxis columns_;
    GrayAxis rows_;
};

} // namespace vl::structured_light
