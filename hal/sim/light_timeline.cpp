// light_timeline.cpp
#include "hal/sim/light_timeline.h"

#include <algorithm>

namespace vl::sim {

LightTimeline::LightTimeline(cv::Size projectorSize) {
    for (Flip& f : flips_)
        f.frame.create(projectorSize, CV_8UC3);
}

void LightTimeline::ledsChanged(int64_t timeNs, bool on) {
    std::lock_guard lock(mutex_);
    leds_[ledCount_ % kLedHistory] = {timeNs, on};
    ++ledCount_;
}

void LightTimeline::projectorFlipped(int64_t vblankNs, const cv::Mat* frame) {
    std::lock_guard lock(mutex_);
    Flip& f = flips_[flipCount_ % kFlipHistory];
    f.t = vblankNs;
    f.dark = frame == nullptr || frame->empty() || cv::countNonZero(frame->reshape(1)) == 0;
    if (!f.dark) {
        if (frame->type() == CV_8UC3 && frame->size() == f.frame.size())
            frame->copyTo(f.frame);
        else
            f.dark = true; // a frame of another format cannot come from our displays
    }
    ++flipCount_;
}

void LightTimeline::illuminationFor(
    int64_t t0, int64_t t1, Illumination& out,
    std::array<cv::Mat, Illumination::kMaxProjectorFrames>& scratch) const {
    std::lock_guard lock(mutex_);
    const double span = static_cast<double>(std::max<int64_t>(t1 - t0, 1));

    // LEDs: walk the events in time order, integrating the "on" time inside [t0, t1). Before
    // the first recorded event the LEDs are off.
    const size_t firstLed = ledCount_ > kLedHistory ? ledCount_ - kLedHistory : 0;
    bool on = false;
    int64_t since = t0;
    double onTime = 0;
    for (size_t i = firstLed; i < ledCount_; ++i) {
        const LedEvent& e = leds_[i % kLedHistory];
        if (e.t <= t0) {
            on = e.on;
            continue;
        }
        if (e.t >= t1)
            break;
        if (on)
            onTime += static_cast<double>(e.t - since);
        since = e.t;
        on = e.on;
    }
    if (on)
        onTime += static_cast<double>(t1 - since);
    out.nirLedFraction = onTime / span;

    // Projector: each flip is on screen from its vblank to the next flip's.
    out.projectorCount = 0;
    const size_t firstFlip = flipCount_ > kFlipHistory ? flipCount_ - kFlipHistory : 0;
    for (size_t i = firstFlip; i < flipCount_; ++i) {
        const Flip& f = flips_[i % kFlipHistory];
        const int64_t start = f.t;
        const int64_t end = i + 1 < flipCount_ ? flips_[(i + 1) % kFlipHistory].t : INT64_MAX;
        const int64_t a = std::max(start, t0), b = std::min(end, t1);
        if (b <= a || f.dark || out.projectorCount == Illumination::kMaxProjectorFrames)
            continue;
        cv::Mat& copy = scratch[out.projectorCount];
        f.frame.copyTo(copy);
        out.projector[out.projectorCount++] = {&copy, static_cast<double>(b - a) / span};
    }
}

} // namespace vl::sim
