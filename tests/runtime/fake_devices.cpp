// fake_devices.cpp
#include "tests/runtime/fake_devices.h"

namespace vl::test {

FakeCamera::FakeCamera(cv::Size size, hal::Clock& clock)
    : size_(size)
    , clock_(clock) {
    // A bright "hand" with darker vertical stripes: textured enough for the motion estimate.
    image_.create(size, CV_8UC1);
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x)
            image_.at<uint8_t>(y, x) =
                static_cast<uint8_t>(150 + 40 * std::sin(x * 0.05) + 30 * std::cos(y * 0.07));
    log_.reserve(100000);
}

Status FakeCamera::start(const hal::ExposureSettings& s) {
    ++starts;
    exposureUs = s.exposureUs;
    std::lock_guard lock(mutex_);
    interrupted_ = false;
    return {};
}

void FakeCamera::stop() {}

Status FakeCamera::setExposure(const hal::ExposureSettings& s) {
    exposureUs = s.exposureUs;
    return {};
}

void FakeCamera::trigger(uint64_t tag, int64_t timeNs) {
    if (stalled)
        return;
    {
        std::lock_guard lock(mutex_);
        pending_ = true;
        tag_ = tag;
        time_ = timeNs;
        if (log_.size() < log_.capacity())
            log_.emplace_back(tag, timeNs);
    }
    cv_.notify_one();
}

void FakeCamera::interrupt() {
    std::lock_guard lock(mutex_);
    interrupted_ = true;
    cv_.notify_all();
}

std::vector<std::pair<uint64_t, int64_t>> FakeCamera::triggers() const {
    std::lock_guard lock(mutex_);
    return log_;
}

Expected<hal::CaptureStatus> FakeCamera::capture(hal::FrameSlot& out,
                                                 std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!cv_.wait_for(lock, timeout, [this] { return pending_ || interrupted_; }))
        return hal::CaptureStatus::Timeout;
    if (interrupted_) {
        interrupted_ = false;
        return hal::CaptureStatus::Interrupted;
    }
    pending_ = false;
    image_.copyTo(out.image);
    out.meta.sequence = ++sequence_;
    out.meta.timestampNs = time_;
    out.meta.triggerTag = tag_;
    out.meta.exposureUs = exposureUs;
    return hal::CaptureStatus::Frame;
}

RecordingDisplay::RecordingDisplay(hal::Clock& clock, cv::Size size, double hz)
    : size_(size)
    , hz_(hz)
    , pacer_(clock, hz) {
    flips_.reserve(100000);
}

Expected<hal::FlipInfo> RecordingDisplay::record(bool dark, bool overlay) {
    const hal::FlipInfo f = pacer_.waitForVblank();
    std::lock_guard lock(mutex_);
    if (flips_.size() < flips_.capacity())
        flips_.push_back({f.vblankNs, dark, overlay});
    return f;
}

Expected<hal::FlipInfo> RecordingDisplay::show(const cv::Mat& frame) {
    const cv::Vec3b px = frame.at<cv::Vec3b>(15, 15);
    return record(cv::countNonZero(frame.reshape(1)) == 0, px[1] == 255 && px[2] == 0);
}

Expected<hal::FlipInfo> RecordingDisplay::blank() {
    return record(true, false);
}

std::vector<Flip> RecordingDisplay::flips() const {
    std::lock_guard lock(mutex_);
    return flips_;
}

Expected<service::OverlayResult>
FixedOverlayPipeline::process(const cv::Mat&, const cv::Mat&,
                              const service::OverlayContext& context, cv::Mat& frame) {
    {
        std::lock_guard lock(mutex_);
        if (processed_.size() < processed_.capacity())
            processed_.push_back(context.captureNs);
    }
    // By hand: cv::Mat::setTo allocates a scalar buffer on every call.
    for (int y = 0; y < frame.rows; ++y) {
        auto* row = frame.ptr<cv::Vec3b>(y);
        for (int x = 0; x < frame.cols; ++x)
            row[x] = (y >= 10 && y < 10 + frame.rows / 2 && x >= 10 && x < 10 + frame.cols / 2)
                         ? cv::Vec3b(0, 255, 0)
                         : cv::Vec3b(0, 0, 0);
    }
    service::OverlayResult r;
    r.veinsFound = true;
    return r;
}

} // namespace vl::test
