// frame.h - one camera frame in a preallocated slot.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace vl::hal {

struct FrameMeta {
    uint64_t sequence = 0;   // per camera, strictly increasing (gaps = frames the camera dropped)
    int64_t timestampNs = 0; // start of exposure, CLOCK_MONOTONIC
    int32_t exposureUs = 0;
    float gain = 0.0f;
    uint64_t triggerTag = 0; // the trigger that started this exposure; 0 when free-running
};

// The image memory is allocated once (CV_8UC1 at the camera size) and reused for every frame;
// cameras write into it, they never reallocate it.
struct FrameSlot {
    cv::Mat image;
    FrameMeta meta;
};

} // namespace vl::hal
