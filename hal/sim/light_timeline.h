// light_timeline.h - the simulated rig's physics of light over time: when the NIR LEDs were
// on and what the projector showed in each refresh.
//
// The simulated GPIO writes the LED switchings, a tap on the display writes every flip, and
// the simulated cameras ask, for each exposure window, how much LED light and which projector
// frames reached the hand. So a scheduler that exposes a NIR frame while the projector shows
// the overlay sees the overlay in that frame, as a real camera would.
//
// A simulated camera renders an exposure some time after it happened (rendering takes
// milliseconds, more on a loaded machine), so the history must reach back far enough: flips
// are kept for the last 256 refreshes (4 s at 60 Hz), and the frames they showed in a pool of
// 24 images in which a frame identical to the previous one (a held pattern) is not stored
// again. An exposure older than what is kept is reported as not covered rather than rendered
// with the wrong light.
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
    // an all-black frame = dark. The frame is copied (unless identical to the previous one).
    void projectorFlipped(int64_t vblankNs, const cv::Mat* frame);

    // The light of exposure [t0, t1): the share of it with LEDs on, and the projector frames on
    // screen during it with their shares. Frames are copied into `scratch` (one per entry, kept
    // allocated between calls) so that they stay valid while the caller renders. Returns false
    // when the exposure is older than the kept history (the light is then unknown).
    bool illuminationFor(int64_t t0Ns, int64_t t1Ns, Illumination& out,
                         std::array<cv::Mat, Illumination::kMaxProjectorFrames>& scratch) const;

private:
    static constexpr size_t kLedHistory = 256;
    static constexpr size_t kFlipHistory = 256;
    static constexpr size_t kImages = 24;
    struct LedEvent {
        int64_t t = 0;
        bool on = false;
    };
    struct Flip {
        int64_t t = 0;
        int image = -1;          // pool slot, -1 = dark
        uint64_t generation = 0; // the slot's generation when the flip was recorded
    };
    struct PoolImage {
        cv::Mat frame; // preallocated at projector size
        uint64_t generation = 0;
    };

    mutable std::mutex mutex_;
    std::array<LedEvent, kLedHistory> leds_{};
    size_t ledCount_ = 0; // total events written (index = count % history)
    std::array<Flip, kFlipHistory> flips_{};
    size_t flipCount_ = 0;
    std::array<PoolImage, kImages> pool_{};
    int lastImage_ = -1;
    size_t nextImage_ = 0;
    uint64_t generation_ = 0;
};

} // namespace vl::sim
