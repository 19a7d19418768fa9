// fake_devices.h - test doubles for the runtime: a triggered camera that draws a synthetic
// hand, a display that records its flips, a pipeline that draws a fixed overlay.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <vector>

#include "daemon/service/overlay_pipeline.h"
#include "hal/core/camera.h"
#include "hal/core/clock.h"
#include "hal/core/display.h"
#include "hal/core/vblank_pacer.h"

namespace vl::test {

class FakeCamera final : public hal::Camera {
public:
    FakeCamera(cv::Size size, hal::Clock& clock);
    [[nodiscard]] std::string describe() const override { return "fake camera"; }
    [[nodiscard]] cv::Size size() const override { return size_; }
    Status start(const hal::ExposureSettings& s) override;
    void stop() override;
    Status setExposure(const hal::ExposureSettings& s) override;
    Expected<hal::CaptureStatus> capture(hal::FrameSlot& out,
                                         std::chrono::milliseconds timeout) override;
    void trigger(uint64_t tag, int64_t timeNs) override;
    [[nodiscard]] bool isTriggered() const override { return true; }
    void interrupt() override;

    std::atomic<bool> stalled{false}; // ignore triggers (a dead sensor)
    std::atomic<int> starts{0};
    std::atomic<int> exposureUs{0};
    // Trigger times, for checking them against the display's flips.
    std::vector<std::pair<uint64_t, int64_t>> triggers() const;

private:
    cv::Size size_;
    hal::Clock& clock_;
    cv::Mat image_;
    mutable std::mutex mutex_;
    std::condition_variable cv_;
    bool pending_ = false;
    bool interrupted_ = false;
    uint64_t tag_ = 0;
    int64_t time_ = 0;
    uint64_t sequence_ = 0;
    std::vector<std::pair<uint64_t, int64_t>> log_;
};

struct Flip {
    int64_t vblankNs = 0;
    bool dark = true;
    bool overlay = false; // the FixedOverlayPipeline's green (pattern frames are grey)
};

class RecordingDisplay final : public hal::Display {
public:
    RecordingDisplay(hal::Clock& clock, cv::Size size, double hz);
    [[nodiscard]] std::string describe() const override { return "recording display"; }
    [[nodiscard]] cv::Size size() const override { return size_; }
    [[nodiscard]] double refreshHz() const override { return hz_; }
    Expected<hal::FlipInfo> show(const cv::Mat& frame) override;
    Expected<hal::FlipInfo> blank() override;
    std::vector<Flip> flips() const;

private:
    Expected<hal::FlipInfo> record(bool dark, bool overlay);
    cv::Size size_;
    double hz_;
    hal::VblankPacer pacer_;
    mutable std::mutex mutex_;
    std::vector<Flip> flips_;
};

class FixedOverlayPipeline final : public service::OverlayPipeline {
public:
    FixedOverlayPipeline() { processed_.reserve(100000); }
    // Exposure starts of the pairs it was given.
    std::vector<int64_t> processed() const {
        std::lock_guard lock(mutex_);
        return processed_;
    }
    [[nodiscard]] const char* name() const override { return "fixed"; }
    Expected<service::OverlayResult> process(const cv::Mat&, const cv::Mat&,
                                             const service::OverlayContext&,
                                             cv::Mat& frame) override;

private:
    mutable std::mutex mutex_;
    std::vector<int64_t> processed_;
};

} // namespace vl::test
