// overlay_frame.h - one projector frame produced by the worker, in a ring slot.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace vl::service {

struct OverlayFrame {
    cv::Mat image;         // CV_8UC3 BGR at projector size, allocated once
    int64_t captureNs = 0; // exposure start of the stereo pair it shows
    int64_t readyNs = 0;   // when the worker finished it
    bool veins = false;    // false = nothing to show (black)
};

} // namespace vl::service
