// light_timeline.cpp
#include "hal/sim/light_timeline.h"

#include <algorithm>
#include <cstring>

namespace vl::sim {

namespace {
bool sameContent(const cv::Mat& a, const cv::Mat& b) {
    if (a.size() != b.size() || a.type() != b.type() || !a.isContinuous() || !b.isContinuous())
        return false;
    return std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}
} // namespace

LightTimeline::LightTimeline(cv::Size projectorSize) {
    for (PoolImage& p : pool_)
        p.frame.create(projectorSize, CV_8UC3);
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
    f.image = -1;
    const bool lit = frame != nullptr && !frame->empty() && frame->type() == CV_8UC3 &&
                     frame->size() == pool_[0].frame.size() &&
                     cv::countNonZero(frame->reshape(1)) > 0;
    if (lit) {
        if (lastImage_ < 0 || !sameContent(*frame, pool_[static_cast<size_t>(lastImage_)].frame)) {
            PoolImage& p = pool_[nextImage_];
            frame->copyTo(p.frame);
            p.generation = ++generation_;
            lastImage_ = static_cast<int>(nextImage_);
            nextImage_ = (nextImage_ + 1) % kImages;
        }
        f.image = lastImage_;
        f.generation = pool_[static_cast<size_t>(lastImage_)].generation;
    }
    ++flipCount_;
}

bool LightTimeline::illuminationFor(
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
    if (flipCount_ > 0 && firstFlip > 0 && flips_[firstFlip % kFlipHistory].t > t0)
        return false; // the exposure began before the oldest flip kept
    for (size_t i = firstFlip; i < flipCount_; ++i) {
        const Flip& f = flips_[i % kFlipHistory];
        const int64_t start = f.t;
        const int64_t end = i + 1 < flipCount_ ? flips_[(i + 1) % kFlipHistory].t : INT64_MAX;
        const int64_t a = std::max(start, t0), b = std::min(end, t1);
        if (b <= a || f.image < 0)
            continue;
        const PoolImage& p = pool_[static_cast<size_t>(f.image)];
        if (p.generation != f.generation)
            return false; // the frame shown then has been recycled
        if (out.projectorCount == Illumination::kMaxProjectorFrames)
            continue;
        cv::Mat& copy = scratch[out.projectorCount];
        p.frame.copyTo(copy);
        out.projector[out.projectorCount++] = {&copy, static_cast<double>(b - a) / span};
    }
    return true;
}

} // namespace vl::sim
