// runtime.h - the running pipeline: backends, rings and the four threads, built from a config.
//
//   capture L --ring--+
//                      +-- worker --ring--> output (projector, LEDs, triggers, scheduler)
//   capture R --ring--+       +--> scan processor
//
// Built by create(), started by start(), stopped (projector blanked, LEDs off) by stop().
// Settings that can change while running are applied by applyHot(); anything else needs a
// new Runtime (the Service decides).
#pragma once

#include <memory>

#include "daemon/config/config.h"
#include "daemon/service/backends.h"
#include "daemon/service/calibration_monitor.h"
#include "daemon/service/capture_thread.h"
#include "daemon/service/control_state.h"
#include "daemon/service/output_thread.h"
#include "daemon/service/overlay_pipeline.h"
#include "daemon/service/runtime_metrics.h"
#include "daemon/service/scan_processor.h"
#include "daemon/service/skin_state.h"
#include "daemon/service/skin_state_builder.h"
#include "daemon/service/worker.h"
#include "pipeline/structured_light/skin_scanner.h"

namespace vl::service {

class Runtime {
public:
    static Expected<std::unique_ptr<Runtime>> create(const config::Config& config,
                                                     hal::Clock& clock);
    ~Runtime();
    Runtime(const Runtime&) = delete;
    Runtime& operator=(const Runtime&) = delete;

    void start();
    // Stops every thread; the projector is blanked and the LEDs switched off first. A skin scan
    // still being decoded is given one second; after that it is abandoned and
    // hasAbandonedWork() is true (the owner must then exit without destroying the runtime).
    void stop();
    [[nodiscard]] bool hasAbandonedWork() const { return abandoned_; }
    void applyHot(const config::Config& config);

    [[nodiscard]] RuntimeMetrics& metrics() { return metrics_; }
    [[nodiscard]] const ControlState& control() const { return control_; }
    [[nodiscard]] const Backends& backends() const { return backends_; }
    [[nodiscard]] const char* pipelineName() const { return pipelineName_; }
    [[nodiscard]] const SkinStore& skin() const { return skin_; }

    // Whether `next` can be applied by applyHot() (true) or needs a new Runtime (false).
    static bool isHotChange(const config::Config& current, const config::Config& next);

    Runtime(Backends backends, std::unique_ptr<OverlayPipeline> pipeline,
            const config::Config& config, hal::Clock& clock);

private:
    Expected<std::string> decodeScan(const ScanImages& images);
    void recordScan(const ScanImages& images) const;
    static OutputSettings outputSettings(const config::Config& c, bool calibrated);
    static WorkerSettings workerSettings(const config::Config& c);

    hal::Clock& clock_;
    Backends backends_;
    const char* pipelineName_;
    RuntimeMetrics metrics_;
    ControlState control_;
    std::atomic<uint32_t> frameSignal_{0};
    ScanPlan plan_;
    PatternTimeline timeline_;
    PatternTimeline litTimeline_;
    SkinStore skin_;
    // Decodes completed scans (on the scan processor's thread); null without a calibration.
    std::unique_ptr<structured_light::SkinScanner> scanner_;
    std::unique_ptr<CalibrationMonitor> calibrationMonitor_; // null: pipeline.check_calibration off
    // What each scan's SkinState is made with; its threads (pipeline.threads, at most 2) also
    // decode the scan.
    SkinStateSettings skinSettings_;
    std::string recordDir_; // where the last scan is kept as a capture; empty = not kept
    SpscRing<hal::FrameSlot> leftRing_, rightRing_;
    SpscRing<OverlayFrame> overlayRing_;
    std::unique_ptr<ScanProcessor> scans_;
    std::unique_ptr<CaptureThread> leftCapture_, rightCapture_;
    std::unique_ptr<Worker> worker_;
    std::unique_ptr<OutputThread> output_;
    hal::ExposureSettings nirExposure_;
    bool running_ = false;
    bool abandoned_ = false;
};

} // namespace vl::service
