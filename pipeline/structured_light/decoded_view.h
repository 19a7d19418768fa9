// decoded_view.h - what decoding one camera's Gray-code sequence yields, per camera pixel.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace vl::structured_light {

struct DecodeStats {
    int litPixels = 0;     // white - black above the lit threshold
    int decodedPixels = 0; // lit, and both axes decoded to codes the projector shows
    int precisePixels = 0; // decoded, with a sub-stripe coordinate on both axes
};

struct DecodedView {
    enum Flag : uint8_t {
        kDecoded = 1,  // both codes valid
        kUPrecise = 2, // u from the stripe-boundary crossings, not the stripe centre
        kVPrecise = 4, // v likewise
    };

    cv::Mat u; // CV_32F projector column (projector pixels, pixel centres at integers); NaN
    cv::Mat v; // CV_32F projector row; NaN where not decoded
    // CV_32S code cell: row index * column codes + column index (indices from 0 at the first
    // used code), -1 = not decoded. Row-major, so that neighbouring pixels have near cells.
    cv::Mat cell;
    cv::Mat lit;   // CV_8U 255 where lit
    cv::Mat flags; // CV_8U Flag bits
    DecodeStats stats;

    [[nodiscard]] cv::Size size() const { return u.size(); }
    [[nodiscard]] bool empty() const { return u.empty(); }
};

} // namespace vl::structured_light
