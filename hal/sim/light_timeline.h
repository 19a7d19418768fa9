// light_timeline.h - the simulated rig's physics of light over time: when the NIR LEDs were
// on and what the projector showed in each refresh.
//
// The simulated GPIO writes the LED switchings, a tap on the display writes every flip, and
// the simulated cameras ask, for each exposure window, how much LED light and which projector
// frames reached the hand. So a scheduler that exposes a NIR frame while the projector shows
// the overlay sees the overlay in that frame, as a real camera would.
#pragma once

#include <array>
#include <cstdint>
#include <mutex>

#include <opencv2/core.hpp>

#include "hal/sim/illumination.h"

namespace vl::sim {

class LightTimeline {
public:
    explicit LightTimeline(cv::Size projectorSize);

    void ledsChanged(int64_t timeNs, bool on);
    // The frame that went on screen at vblankNs (CV_8UC3 BGR at projector size); nullptr or
    // an all-black frame = dark. The frame is copied.
    void projectorFlipped(int64_t vblankNs, const cv::Mat* frame);

    // The light of exposure [t0, t1): the share of it with LEDs on, and the projector frames on
    // screen during it with their shares. Frames are copied into `scratch` (one per entry, kept
    // allocated between calls) so that they stay valid while the caller renders.
    void illuminationFor(int64_t t0Ns, int64_t t1Ns, Illumination& out,
                         std::array<cv::Mat, Illumination::kMaxProjectorFrames>& scratch) const;

private:
    static constexpr size_t kLedHistory = 64;
    static constexpr size_t kFlipHistory = 8;
    struct LedEvent {
        int64_t t = 0;
        bool on = false;
    };
    struct Flip {
        int64_t t = 0;
        bool dark = true;
        cv::Mat frame; // preallocated at projector size
    };

    mutable std::mutex mutex_;
    std::array<LedEvent, kLedHistory> leds_{};
    size_t ledCount_ = 0; // total events written (index = count % history)
    std::array<Flip, kFlipHistory> flips_{};
    size_t flipCount_ = 0;
};

} // namespace vl::sim
