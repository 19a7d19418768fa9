// worker.h - the worker thread: takes the newest stereo pair, measures motion and hand
// presence, runs the overlay pipeline within its budget, and collects skin-scan frames.
//
// It never blocks capture (the rings drop, counted, when it falls behind) and never waits on
// the output thread (no free overlay slot = the overlay is dropped, counted).
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <thread>

#include "daemon/service/control_state.h"
#include "daemon/service/overlay_frame.h"
#include "daemon/service/overlay_pipeline.h"
#include "daemon/service/pattern_timeline.h"
#include "daemon/service/runtime_metrics.h"
#include "daemon/service/scan_collector.h"
#include "daemon/service/scan_processor.h"
#include "daemon/service/skin_fit.h"
#include "daemon/service/skin_state.h"
#include "daemon/service/spsc_ring.h"
#include "daemon/service/stereo_pairer.h"
#include "hal/core/clock.h"
#include "pipeline/tracking/global_motion.h"

namespace vl::service {

struct WorkerSettings {
    double budgetMs = 25.0;
    int64_t pairToleranceNs = 4'000'000;
    double motionThresholdPx = 1.5;
    double handFraction = 0.12; // share of the view the hand must cover to count as present
    int64_t readoutNs = 0;      // rolling-shutter readout (free-running cameras)
};

class Worker {
public:
    using FrameRing = SpscRing<hal::FrameSlot>;
    using OverlayRing = SpscRing<OverlayFrame>;

    Worker(FrameRing& left, FrameRing& right, OverlayRing& overlays,
           std::unique_ptr<OverlayPipeline> pipeline, const ScanPlan& plan, cv::Size frameSize,
           ScanProcessor* scans, const PatternTimeline& timeline,
           const PatternTimeline& litTimeline, const SkinStore& skin, RuntimeMetrics& metrics,
           ControlState& control, std::atomic<uint32_t>& frameSignal, hal::Clock& clock,
           const WorkerSettings& settings);
    ~Worker();
    Worker(const Worker&) = delete;
    Worker& operator=(const Worker&) = delete;

    void start();
    void stop();
    void setSettings(const WorkerSettings& settings); // from the main thread, on reload

private:
    void run();
    void handleNir(const hal::FrameSlot& left, const hal::FrameSlot& right);
    void handleFreeRunning(const hal::FrameSlot& left, const hal::FrameSlot& right);
    void handleScanFrame(const hal::TriggerTag& tag, const hal::FrameSlot& left,
                         const hal::FrameSlot& right);
    // Hands an acquired scan that found the decoder busy over, once it is free.
    void submitPendingScan();

    FrameRing& left_;
    FrameRing& right_;
    OverlayRing& overlays_;
    std::unique_ptr<OverlayPipeline> pipeline_;
    const char* fallbackReason_ = ""; // as last logged (logged when it changes)
    int64_t overlayLogNs_ = 0;        // when it was logged
    ScanCollector scan_;
    ScanProcessor* scans_;
    uint32_t pendingScan_ = 0; // an acquired scan waiting for the decoder (0 = none)
    const PatternTimeline& timeline_;
    const PatternTimeline& lit_;
    const SkinStore& skin_;
    SkinFit skinFit_; // whether the hand is still where the newest skin scan saw it
    RuntimeMetrics& metrics_;
    ControlState& control_;
    std::atomic<uint32_t>& frameSignal_;
    hal::Clock& clock_;

    std::atomic<bool> stop_{false};
    std::thread thread_;
    StereoPairer pairer_;
    tracking::GlobalMotionEstimator motion_;
    std::atomic<double> budgetMs_;
    std::atomic<double> motionThresholdPx_;
    std::atomic<double> handFraction_;
    std::atomic<int64_t> readoutNs_;
    static constexpr int kHandAbsentFrames = 3;
    int framesWithoutHand_ = kHandAbsentFrames; // no hand until one is seen
};

} // namespace vl::service
