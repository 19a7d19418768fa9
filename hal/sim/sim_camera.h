// sim_camera.h - a camera of the simulated rig (camera.backend = "sim").
//
// Triggered: each trigger() starts an exposure at the given time; capture() waits for the
// next trigger, lets the exposure end on the clock, asks the light timeline what lit the hand
// during it (LEDs, projector frames) and renders the view. Triggers that arrive while a frame
// renders wait in a small queue; when it is full the oldest is dropped (and counted), as a
// real triggered sensor misses a trigger while it reads out.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>

#include "hal/core/camera.h"
#include "hal/core/clock.h"
#include "hal/sim/light_timeline.h"
#include "hal/sim/sim_rig.h"

namespace vl::sim {

class SimCamera final : public hal::Camera {
public:
    // `epochNs` is the clock time at which the rig's motion script starts.
    SimCamera(std::shared_ptr<SimRig> rig, io::View view, std::shared_ptr<LightTimeline> light,
              hal::Clock& clock, int64_t epochNs);

    [[nodiscard]] std::string describe() const override;
    [[nodiscard]] cv::Size size() const override { return rig_->cameraSize(); }
    Status start(const hal::ExposureSettings& settings) override;
    void stop() override;
    Status setExposure(const hal::ExposureSettings& settings) override;
    Expected<hal::CaptureStatus> capture(hal::FrameSlot& out,
                                         std::chrono::milliseconds timeout) override;
    void trigger(uint64_t tag, int64_t timeNs) override;
    [[nodiscard]] bool isTriggered() const override { return true; }
    void interrupt() override;

    [[nodiscard]] uint64_t droppedTriggers() const { return dropped_.load(); }
    // NIR frames (LED-lit, triggered for a dark refresh) and how many of them the projector's
    // light reached anyway: the figure a correct scheduler keeps at zero.
    [[nodiscard]] uint64_t nirFrames() const { return nirFrames_.load(); }
    [[nodiscard]] uint64_t nirFramesLitByProjector() const { return nirPolluted_.load(); }
    // Exposures dropped because rendering fell behind the light timeline's history.
    [[nodiscard]] uint64_t historyMisses() const { return historyMisses_.load(); }

private:
    struct Trigger {
        uint64_t tag = 0;
        int64_t timeNs = 0;
    };
    static constexpr size_t kQueue = 4;

    std::shared_ptr<SimRig> rig_;
    io::View view_;
    std::shared_ptr<LightTimeline> light_;
    hal::Clock& clock_;
    int64_t epochNs_;

    std::mutex mutex_;
    std::condition_variable cv_;
    std::array<Trigger, kQueue> queue_{};
    size_t head_ = 0, count_ = 0;
    bool running_ = false;
    bool interrupted_ = false;
    std::atomic<int> exposureUs_{8000};
    std::atomic<double> gain_{1.0};
    std::atomic<uint64_t> dropped_{0};
    std::atomic<uint64_t> nirFrames_{0};
    std::atomic<uint64_t> nirPolluted_{0};
    std::atomic<uint64_t> historyMisses_{0};
    uint64_t sequence_ = 0;

    Illumination illumination_;
    std::array<cv::Mat, Illumination::kMaxProjectorFrames> scratch_;
};

} // namespace vl::sim
