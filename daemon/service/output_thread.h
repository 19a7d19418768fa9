// output_thread.h - the conductor: owns the projector and paces everything by its refreshes.
//
// Each loop iteration is one projector refresh. It runs the mode scheduler, switches the LED
// line with the mode, and decides what the refresh shows:
//  - NIR / BLANK: even refreshes are dark and the cameras are triggered at their start, so no
//    projector light ever reaches a NIR exposure (exposure + LED settle < refresh period);
//    odd refreshes show the newest overlay if it is fresh (younger than max_overlay_age_ms)
//    and the mode is NIR, else black.
//  - SCAN: after the LEDs have settled off, one step of the scan plan per refresh: the pattern
//    goes on screen and the cameras are triggered with a tag naming it. The next step waits
//    until the exposure has ended and no more than `maxOutstanding` triggers are unanswered,
//    so a slow camera stretches the scan instead of mixing patterns.
// Triggers are skipped (counted) while the cameras still owe frames for earlier ones.
//
// With free-running cameras (camera.sync = "free") nothing is triggered. Instead the
// exposures are predicted from the cameras' recent timestamps and period, and every refresh
// that would overlap one (exposure + rolling-shutter readout, with a margin) stays dark; an
// unknown phase keeps the projector dark. In SCAN each pattern is held until both cameras have
// delivered a frame exposed entirely after it appeared, and its on-screen interval goes into
// the PatternTimeline through which the worker assigns frames to patterns.
#pragma once

#include <array>
#include <atomic>
#include <thread>

#include "daemon/service/capture_thread.h"
#include "daemon/service/control_state.h"
#include "daemon/service/mode_scheduler.h"
#include "daemon/service/overlay_frame.h"
#include "daemon/service/pattern_timeline.h"
#include "daemon/service/runtime_metrics.h"
#include "daemon/service/scan_plan.h"
#include "daemon/service/spsc_ring.h"
#include "hal/core/camera.h"
#include "hal/core/display.h"
#include "hal/core/gpio.h"

namespace vl::service {

struct OutputSettings {
    int maxOverlayAgeMs = 150;
    int ledSettleUs = 300;
    hal::ExposureSettings nirExposure;
    hal::ExposureSettings scanExposure;
    int cameraTimeoutMs = 1000;
    int maxOutstanding = 2;
    bool freeRunning = false; // camera.sync = "free"
    int readoutUs = 0;
    bool calibrated = true;
    ScheduleParams schedule;
};

struct OutputDevices {
    hal::Display* display = nullptr;
    std::array<hal::Camera*, 2> cameras{};
    std::array<CaptureThread*, 2> capture{};
    hal::Gpio* gpio = nullptr; // may be null (gpio.backend = "none")
    int ledLine = -1;
    int triggerLine = -1;
};

class OutputThread {
public:
    using OverlayRing = SpscRing<OverlayFrame>;

    OutputThread(const OutputDevices& devices, OverlayRing& overlays, const ScanPlan& plan,
                 PatternTimeline& timeline, PatternTimeline& litTimeline, ControlState& control,
                 RuntimeMetrics& metrics, hal::Clock& clock, const OutputSettings& settings);
    ~OutputThread();
    OutputThread(const OutputThread&) = delete;
    OutputThread& operator=(const OutputThread&) = delete;

    void start();
    // Stops after the current refresh, blanks the projector and switches the LEDs off.
    void stop();
    // Thread-safe: new settings take effect at the next refresh.
    void setSettings(const OutputSettings& settings);

private:
    void run();
    void enterMode(Mode mode, int64_t now);
    void refreshNir(Mode mode, int64_t now);
    void refreshScan(int64_t now);
    void refreshNirFree(Mode mode, int64_t now);
    void refreshScanFree(int64_t now);
    void showOverlayOrBlank(Mode mode, int64_t now);
    void showStep(const ScanStep& step);
    [[nodiscard]] bool exposureOverlaps(int64_t fromNs, int64_t toNs) const;
    bool canTrigger(int64_t now);
    void trigger(hal::TriggerTag::Kind kind, int pattern, int64_t vblankNs);
    void setLeds(bool on, int64_t now);
    void applyExposure(const hal::ExposureSettings& settings);
    void recordFlip(const Expected<hal::FlipInfo>& flip);
    void takeNewestOverlay();

    OutputDevices dev_;
    OverlayRing& overlays_;
    ScanPlan plan_;
    PatternTimeline& timeline_;
    PatternTimeline& lit_;
    bool lastFlipLit_ = false;
    ControlState& control_;
    RuntimeMetrics& metrics_;
    hal::Clock& clock_;

    std::mutex settingsMutex_;
    OutputSettings pendingSettings_;
    std::atomic<bool> settingsChanged_{false};
    OutputSettings settings_;

    std::atomic<bool> stop_{false};
    std::thread thread_;
    ModeScheduler scheduler_;
    Mode mode_ = Mode::Blank;
    uint64_t refresh_ = 0;
    bool ledsOn_ = false;
    int64_t ledsSettledNs_ = 0;
    int64_t periodNs_ = 16'666'667;
    int64_t lastVblankNs_ = 0;
    int64_t stepStartNs_ = 0;

    uint32_t triggerSeq_ = 0;
    int64_t lastTriggerNs_ = 0;
    uint16_t scanId_ = 0;
    size_t scanStep_ = 0;
    int64_t scanAllTriggeredNs_ = 0;
    uint64_t lastScanEvent_ = 0;

    OverlayFrame current_;
    bool hasCurrent_ = false;
    cv::Mat patternGray_, patternFrame_;
    bool displayOk_ = true;
};

} // namespace vl::service
