// display.h - the projector, as the output thread drives it.
//
// Backends: kms (DRM/KMS, hal/drm), png (writes frames to a folder), null. The output thread
// owns the display; show() and blank() are paced by the vertical blank. While the projector is
// gone (unplugged) they fail, naming it, still at the refresh cadence, and succeed again once
// the backend has it back.
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"

namespace vl::hal {

struct FlipInfo {
    uint64_t sequence = 0; // refresh counter of the display
    int64_t vblankNs = 0;  // when the frame went on screen, CLOCK_MONOTONIC
};

class Display {
public:
    virtual ~Display() = default;

    [[nodiscard]] virtual std::string describe() const = 0;
    [[nodiscard]] virtual cv::Size size() const = 0;
    [[nodiscard]] virtual double refreshHz() const = 0;

    // Puts `frame` (CV_8UC3 BGR at size()) on screen at the next vertical blank and returns
    // once it is there. No allocation in steady state.
    virtual Expected<FlipInfo> show(const cv::Mat& frame) = 0;
    // Black from the next vertical blank on.
    virtual Expected<FlipInfo> blank() = 0;
};

} // namespace vl::hal
