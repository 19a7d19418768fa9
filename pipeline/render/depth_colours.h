// depth_colours.h - the colour legend of the projected veins: colour = depth of the centreline
// below the skin. Projected onto skin the hue must read at a glance, so the ramp runs through
// five well-separated anchors and is linear between them (BGR, full brightness):
//
//   depth below the skin   colour          meaning for the needle
//   <= 1 mm                cyan            very superficial
//      2.5 mm              green           typical superficial hand vein
//      4 mm                yellow          deeper
//      5.5 mm              orange          deep
//   >= 7 mm                red             very deep / unsure
//   unknown                white           no skin scan, or seen but not measured
//                                          (stereo::VeinFrame::unmeasured)
//
// (The legend of the README is this table.)
#pragma once

#include <array>
#include <cmath>

#include <opencv2/core.hpp>

namespace vl::render {

struct DepthAnchor {
    float depthMm;
    cv::Vec3b bgr;
    const char* name;
};

inline const std::array<DepthAnchor, 5> kDepthLegend{{
    {1.0f, {255, 255, 0}, "cyan"},
    {2.5f, {0, 255, 0}, "green"},
    {4.0f, {0, 255, 255}, "yellow"},
    {5.5f, {0, 140, 255}, "orange"},
    {7.0f, {0, 0, 255}, "red"},
}};
inline const cv::Vec3b kUnknownDepthColour{255, 255, 255};

// The legend colour of a depth (NaN = unknown).
[[nodiscard]] inline cv::Vec3b depthColour(float depthMm) {
    if (!(depthMm == depthMm))
        return kUnknownDepthColour;
    if (depthMm <= kDepthLegend.front().depthMm)
        return kDepthLegend.front().bgr;
    for (size_t i = 1; i < kDepthLegend.size(); ++i) {
        const DepthAnchor& a = kDepthLegend[i - 1];
        const DepthAnchor& b = kDepthLegend[i];
        if (depthMm <= b.depthMm) {
            const float t = (depthMm - a.depthMm) / (b.depthMm - a.depthMm);
            cv::Vec3b c;
            for (int k = 0; k < 3; ++k)
                c[k] = static_cast<uint8_t>(std::lround(a.bgr[k] + t * (b.bgr[k] - a.bgr[k])));
            return c;
        }
    }
    return kDepthLegend.back().bgr;
}

} // namespace vl::render
