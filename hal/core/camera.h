// camera.h - one camera, as the capture thread drives it.
//
// Backends: sim (hal/sim), replay (hal/replay), libcamera, v4l2. A capture thread owns one
// camera; trigger(), setExposure() and interrupt() may also be called from other threads (the
// output thread switches the exposure with the mode, right before the next trigger).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "hal/core/frame.h"
#include "pipeline/base/expected.h"

namespace vl::hal {

struct ExposureSettings {
    int exposureUs = 8000;
    double gain = 1.0;
    double frameRate = 30.0; // free-running rate; triggered cameras follow their triggers
};

enum class CaptureStatus {
    Frame,       // `out` holds a new frame
    Timeout,     // nothing within the timeout (a stall if it keeps happening)
    Interrupted, // interrupt() was called
};

class Camera {
public:
    virtual ~Camera() = default;

    [[nodiscard]] virtual std::string describe() const = 0;
    [[nodiscard]] virtual cv::Size size() const = 0;

    virtual Status start(const ExposureSettings& settings) = 0;
    virtual void stop() = 0;
    // Applies to exposures that start after the call (for triggered backends: to the next
    // trigger); thread-safe; no allocation (called by the output thread at mode switches).
    virtual Status setExposure(const ExposureSettings& settings) = 0;

    // Waits at most `timeout` for the next frame and copies it into out.image, which the caller
    // preallocated as CV_8UC1 at size(). No allocation in steady state.
    virtual Expected<CaptureStatus> capture(FrameSlot& out, std::chrono::milliseconds timeout) = 0;

    // An exposure trigger at `timeNs` (the start of a dark projector refresh). Triggered
    // backends start an exposure and tag the resulting frame; hardware-triggered backends note
    // the tag to label the frame whose timestamp follows it. Free-running backends ignore it.
    virtual void trigger(uint64_t tag, int64_t timeNs) {
        (void)tag;
        (void)timeNs;
    }
    [[nodiscard]] virtual bool isTriggered() const { return false; }

    // Makes a blocked capture() return Interrupted (shutdown). Safe from any thread.
    virtual void interrupt() = 0;
};

} // namespace vl::hal
