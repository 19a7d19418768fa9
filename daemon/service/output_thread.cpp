// output_thread.cpp
#include "daemon/service/output_thread.h"

#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

namespace vl::service {

namespace {
constexpr uint32_t kSeqMask = 0xffffff; // the tag's trigger counter has 24 bits
} // namespace

OutputThread::OutputThread(const OutputDevices& devices, OverlayRing& overlays,
                           const ScanPlan& plan, PatternTimeline& timeline,
                           PatternTimeline& litTimeline, ControlState& control,
                           RuntimeMetrics& metrics, hal::Clock& clock,
                           const OutputSettings& settings)
    : dev_(devices)
    , overlays_(overlays)
    , plan_(plan)
    , timeline_(timeline)
    , lit_(litTimeline)
    , control_(control)
    , metrics_(metrics)
    , clock_(clock)
    , settings_(settings)
    , scheduler_(settings.schedule) {
    const cv::Size size = dev_.display->size();
    current_.image.create(size, CV_8UC3);
    patternGray_.create(plan_.layout().projectorSize(), CV_8UC1);
    patternFrame_.create(size, CV_8UC3);
    periodNs_ = static_cast<int64_t>(1e9 / dev_.display->refreshHz());
}

OutputThread::~OutputThread() {
    stop();
}

void OutputThread::start() {
    stop_ = false;
    thread_ = std::thread([this] { run(); });
}

void OutputThread::stop() {
    if (!thread_.joinable())
        return;
    stop_ = true;
    thread_.join();
}

void OutputThread::setSettings(const OutputSettings& s) {
    std::lock_guard lock(settingsMutex_);
    pendingSettings_ = s;
    settingsChanged_ = true;
}

void OutputThread::setLeds(bool on, int64_t now) {
    if (on == ledsOn_)
        return;
    ledsOn_ = on;
    ledsSettledNs_ = now + int64_t{settings_.ledSettleUs} * hal::kNsPerUs;
    if (on)
        control_.nirValidFromNs.store(ledsSettledNs_, std::memory_order_relaxed);
    if (dev_.gpio && dev_.ledLine >= 0) {
        if (auto s = dev_.gpio->set(dev_.ledLine, on); !s) {
            spdlog::error("output: cannot switch the NIR LEDs {}: {}", on ? "on" : "off",
                          s.error().message);
        } else {
            spdlog::info("NIR LEDs {}", on ? "on" : "off");
            const hal::GpioLineTiming t = dev_.gpio->timing(dev_.ledLine);
            metrics_.ledsOn.store(on, std::memory_order_relaxed);
            metrics_.ledSwitches.store(t.switches, std::memory_order_relaxed);
            metrics_.ledLastSwitchNs.store(t.lastChangeNs ? t.lastChangeNs : now,
                                           std::memory_order_relaxed);
            metrics_.ledMaxSetNs.store(t.maxSetNs, std::memory_order_relaxed);
        }
    }
}

void OutputThread::enterMode(Mode mode, int64_t now) {
    const Mode previous = mode_;
    mode_ = mode;
    control_.mode.store(mode, std::memory_order_relaxed);
    metrics_.mode.store(mode, std::memory_order_relaxed);
    metrics_.blankReason.store(scheduler_.blankReason(), std::memory_order_relaxed);
    // The log says what happens in the order it happens: the mode, then the LEDs.
    if (mode == Mode::Scan) {
        ++scanId_;
        if (scanId_ == 0)
            scanId_ = 1;
        spdlog::info("mode {} -> SCAN: skin scan {} ({} images)", modeName(previous), scanId_,
                     plan_.steps().size());
        setLeds(false, now);
        applyExposure(settings_.scanExposure);
        control_.scanId.store(scanId_, std::memory_order_relaxed);
        scanStep_ = 0;
        scanAllTriggeredNs_ = 0;
        return;
    }
    if (mode == Mode::Blank && previous == Mode::Blank)
        spdlog::info("mode BLANK: {}", blankReasonName(scheduler_.blankReason()));
    else if (mode == Mode::Blank)
        spdlog::info("mode {} -> BLANK ({})", modeName(previous),
                     blankReasonName(scheduler_.blankReason()));
    else
        spdlog::info("mode {} -> NIR", modeName(previous));
    if (previous == Mode::Scan)
        timeline_.end(now);
    setLeds(true, now);
    if (previous == Mode::Scan)
        applyExposure(settings_.nirExposure);
}

void OutputThread::applyExposure(const hal::ExposureSettings& settings) {
    // Set on the cameras here, before the first trigger of the new mode, so that no frame of
    // the new mode is exposed with the old mode's settings; the capture threads remember it
    // for camera restarts.
    for (size_t i = 0; i < 2; ++i) {
        if (auto s = dev_.cameras[i]->setExposure(settings); !s)
            spdlog::warn("output: cannot set the exposure of {}: {}", dev_.cameras[i]->describe(),
                         s.error().message);
        dev_.capture[i]->rememberExposure(settings);
    }
}

bool OutputThread::canTrigger(int64_t now) {
    uint32_t answered = kSeqMask;
    bool any = false;
    for (size_t i = 0; i < 2; ++i) {
        const hal::TriggerTag t =
            hal::TriggerTag::decode(metrics_.camera[i].lastTag.load(std::memory_order_relaxed));
        const uint32_t behind = (triggerSeq_ - t.refresh) & kSeqMask;
        const uint32_t owed = t.kind == hal::TriggerTag::Kind::None ? triggerSeq_ : behind;
        answered = any ? std::max(answered, owed) : owed;
        any = true;
    }
    if (answered < static_cast<uint32_t>(settings_.maxOutstanding))
        return true;
    // A camera that lost its triggers (restart, dropped trigger) must not stall the scheme
    // forever: after the camera timeout the next trigger goes out regardless.
    return now - lastTriggerNs_ > int64_t{settings_.cameraTimeoutMs} * hal::kNsPerMs;
}

void OutputThread::trigger(hal::TriggerTag::Kind kind, int pattern, int64_t vblankNs) {
    triggerSeq_ = (triggerSeq_ + 1) & kSeqMask;
    hal::TriggerTag tag;
    tag.kind = kind;
    tag.pattern = static_cast<uint16_t>(pattern);
    tag.scan = scanId_;
    tag.refresh = triggerSeq_;
    const uint64_t code = tag.encode();
    if (dev_.gpio && dev_.triggerLine >= 0) {
        (void)dev_.gpio->set(dev_.triggerLine, true);
        (void)dev_.gpio->set(dev_.triggerLine, false);
    }
    const int64_t now = clock_.nowNs();
    for (size_t i = 0; i < 2; ++i) {
        dev_.cameras[i]->trigger(code, vblankNs);
        dev_.capture[i]->noteTrigger(now);
    }
    lastTriggerNs_ = now;
    metrics_.triggers.fetch_add(1, std::memory_order_relaxed);
}

void OutputThread::recordFlip(const Expected<hal::FlipInfo>& flip) {
    metrics_.refreshes.fetch_add(1, std::memory_order_relaxed);
    if (flip) {
        lastVblankNs_ = flip->vblankNs;
        if (lastFlipLit_)
            lit_.end(flip->vblankNs); // the lit refresh ended with this flip
        lastFlipLit_ = false;
        if (!displayOk_)
            spdlog::info("output: {} is back", dev_.display->describe());
        displayOk_ = true;
        return;
    }
    metrics_.displayErrors.fetch_add(1, std::memory_order_relaxed);
    if (displayOk_)
        spdlog::error("output: {}: {}", dev_.display->describe(), flip.error().message);
    displayOk_ = false;
    // Keep the refresh cadence while the display is gone.
    clock_.sleepUntil(clock_.nowNs() + periodNs_);
}

void OutputThread::takeNewestOverlay() {
    const size_t n = overlays_.available();
    if (n == 0)
        return;
    OverlayFrame& newest = overlays_.peek(n - 1);
    newest.image.copyTo(current_.image);
    current_.captureNs = newest.captureNs;
    current_.readyNs = newest.readyNs;
    current_.veins = newest.veins;
    hasCurrent_ = true;
    overlays_.release(n);
}

void OutputThread::refreshNir(Mode mode, int64_t now) {
    if (refresh_ % 2 == 0) {
        // The exposure refresh: dark, and the cameras expose in it.
        auto flip = dev_.display->blank();
        recordFlip(flip);
        if (flip && ledsOn_ && now >= ledsSettledNs_) {
            if (canTrigger(now))
                trigger(hal::TriggerTag::Kind::Nir, 0, flip->vblankNs);
            else
                metrics_.triggersSkipped.fetch_add(1, std::memory_order_relaxed);
        }
        return;
    }
    showOverlayOrBlank(mode, now);
}

void OutputThread::showOverlayOrBlank(Mode mode, int64_t now) {
    takeNewestOverlay();
    const int64_t showAt = now + periodNs_;
    const bool fresh = hasCurrent_ && showAt - current_.captureNs <=
                                          int64_t{settings_.maxOverlayAgeMs} * hal::kNsPerMs;
    if (mode == Mode::Nir && fresh && current_.veins) {
        auto flip = dev_.display->show(current_.image);
        recordFlip(flip);
        if (flip) {
            lit_.begin(0, hal::TriggerTag::Kind::None, 0, flip->vblankNs);
            lastFlipLit_ = true;
            metrics_.overlaysShown.fetch_add(1, std::memory_order_relaxed);
            metrics_.latencyUs.record(static_cast<double>(flip->vblankNs - current_.captureNs) *
                                      1e-3);
            if (metrics_.firstOverlayNs.load(std::memory_order_relaxed) == 0)
                metrics_.firstOverlayNs.store(flip->vblankNs, std::memory_order_relaxed);
            metrics_.lastOverlayNs.store(flip->vblankNs, std::memory_order_relaxed);
        }
        return;
    }
    if (mode == Mode::Nir && hasCurrent_ && !fresh)
        metrics_.staleBlanks.fetch_add(1, std::memory_order_relaxed);
    recordFlip(dev_.display->blank());
}

void OutputThread::refreshScan(int64_t now) {
    const auto& steps = plan_.steps();
    if (now < ledsSettledNs_) {
        recordFlip(dev_.display->blank()); // the LED ring is still dimming
        return;
    }
    if (scanStep_ >= steps.size()) {
        recordFlip(dev_.display->blank()); // every image shown: waiting for the worker
        if (now - scanAllTriggeredNs_ > int64_t{settings_.cameraTimeoutMs} * hal::kNsPerMs) {
            spdlog::warn("scan {}: frames missing {} ms after the last pattern", scanId_,
                         settings_.cameraTimeoutMs);
            metrics_.scansFailed.fetch_add(1, std::memory_order_relaxed);
            scheduler_.scanEnded(ScanOutcome::Failed, now);
        }
        return;
    }
    const int64_t exposureEnd =
        lastTriggerNs_ + int64_t{settings_.scanExposure.exposureUs} * hal::kNsPerUs;
    const bool ready = (scanStep_ == 0 || now >= exposureEnd) && canTrigger(now);
    if (!ready) {
        recordFlip(dev_.display->show(patternFrame_)); // hold the pattern being exposed
        return;
    }
    const ScanStep& step = steps[scanStep_];
    showStep(step);
    auto flip = dev_.display->show(patternFrame_);
    recordFlip(flip);
    if (!flip)
        return;
    trigger(step.kind, step.pattern, flip->vblankNs);
    metrics_.patternsShown.fetch_add(1, std::memory_order_relaxed);
    if (++scanStep_ == steps.size())
        scanAllTriggeredNs_ = clock_.nowNs();
}

void OutputThread::showStep(const ScanStep& step) {
    plan_.layout().render(plan_.layout().patternAt(step.pattern), patternGray_);
    if (patternGray_.size() == patternFrame_.size())
        cv::cvtColor(patternGray_, patternFrame_, cv::COLOR_GRAY2BGR);
    else
        patternFrame_.setTo(0); // layout and display disagree (checked at start-up)
}

bool OutputThread::exposureOverlaps(int64_t from, int64_t to) const {
    const int64_t margin = hal::kNsPerMs;
    const int64_t window =
        int64_t{settings_.nirExposure.exposureUs + settings_.readoutUs} * hal::kNsPerUs + margin;
    for (const CameraMetrics& cam : metrics_.camera) {
        const int64_t ts = cam.lastTimestampNs.load(std::memory_order_acquire);
        const int64_t period = cam.periodNs.load(std::memory_order_relaxed);
        if (ts <= 0 || period <= 0)
            return true; // phase unknown: stay dark
        // Exposures start at ts + k * period; check those that can touch [from, to).
        const int64_t kFirst = std::max<int64_t>(0, (from - window - ts) / period);
        for (int64_t k = kFirst; ts + k * period - margin < to; ++k) {
            const int64_t start = ts + k * period - margin;
            if (start + window + margin > from)
                return true;
        }
    }
    return false;
}

void OutputThread::refreshNirFree(Mode mode, int64_t now) {
    // The refresh the next flip lands in: the first vblank after now - or the one after that,
    // if now is so close to it that the flip may miss it (a late thread must not show the
    // overlay in a refresh it did not check).
    int64_t next = now;
    if (lastVblankNs_ > 0) {
        next = lastVblankNs_ + periodNs_;
        if (next <= now)
            next += ((now - next) / periodNs_ + 1) * periodNs_;
    }
    const int64_t end = next - now < 2 * hal::kNsPerMs ? next + 2 * periodNs_ : next + periodNs_;
    if (exposureOverlaps(next, end)) {
        recordFlip(dev_.display->blank());
        return;
    }
    showOverlayOrBlank(mode, now);
}

void OutputThread::refreshScanFree(int64_t now) {
    const auto& steps = plan_.steps();
    if (now < ledsSettledNs_) {
        recordFlip(dev_.display->blank());
        return;
    }
    if (scanStep_ >= steps.size()) {
        recordFlip(dev_.display->blank());
        if (now - scanAllTriggeredNs_ > int64_t{settings_.cameraTimeoutMs} * hal::kNsPerMs) {
            metrics_.scansFailed.fetch_add(1, std::memory_order_relaxed);
            scheduler_.scanEnded(ScanOutcome::Failed, now);
        }
        return;
    }
    // The step on screen is done once both cameras delivered a frame exposed after it began.
    bool done = scanStep_ == 0;
    if (!done) {
        done = true;
        for (const CameraMetrics& cam : metrics_.camera)
            done = done && cam.lastTimestampNs.load(std::memory_order_acquire) >=
                               stepStartNs_ + hal::kNsPerMs;
    }
    if (!done) {
        recordFlip(dev_.display->show(patternFrame_));
        return;
    }
    const ScanStep& step = steps[scanStep_];
    showStep(step);
    auto flip = dev_.display->show(patternFrame_);
    recordFlip(flip);
    if (!flip)
        return;
    stepStartNs_ = flip->vblankNs;
    timeline_.begin(scanId_, step.kind, static_cast<uint16_t>(step.pattern), stepStartNs_);
    metrics_.patternsShown.fetch_add(1, std::memory_order_relaxed);
    if (++scanStep_ == steps.size())
        scanAllTriggeredNs_ = clock_.nowNs();
}

void OutputThread::run() {
    enterMode(Mode::Blank, clock_.nowNs());
    while (!stop_.load(std::memory_order_relaxed)) {
        if (settingsChanged_.exchange(false)) {
            std::lock_guard lock(settingsMutex_);
            settings_ = pendingSettings_;
            scheduler_.setParams(settings_.schedule);
            applyExposure(mode_ == Mode::Scan ? settings_.scanExposure : settings_.nirExposure);
        }
        const int64_t now = clock_.nowNs();

        // The worker's verdict on the running scan.
        const uint64_t event = control_.scanEvent.load(std::memory_order_acquire);
        if (event != lastScanEvent_) {
            lastScanEvent_ = event;
            if (mode_ == Mode::Scan && (event >> 8) == scanId_) {
                const uint64_t outcome = event & 0xff;
                scheduler_.scanEnded(outcome == kScanAcquired    ? ScanOutcome::Completed
                                     : outcome == kScanAbandoned ? ScanOutcome::Abandoned
                                                                 : ScanOutcome::Failed,
                                     now);
            }
        }

        SchedulerInputs in;
        in.nowNs = now;
        in.calibrated = settings_.calibrated;
        in.devicesOk =
            displayOk_ && metrics_.camera[0].healthy.load() && metrics_.camera[1].healthy.load();
        in.handPresent = control_.handPresent.load(std::memory_order_relaxed);
        in.motionAtNs = control_.motionAtNs.load(std::memory_order_acquire);
        in.motionPx = control_.motionPx.load(std::memory_order_relaxed);
        in.skinStale = control_.skinStale.load(std::memory_order_relaxed);
        const uint64_t timedOutBefore = scheduler_.scansTimedOut();
        const Mode next = scheduler_.update(in);
        if (scheduler_.scansTimedOut() != timedOutBefore) {
            // The worker never reported on this scan (its frames were lost on the way): said
            // and counted like any other failed scan.
            metrics_.scansFailed.fetch_add(1, std::memory_order_relaxed);
            spdlog::warn("scan {}: not acquired within scan_timeout_ms ({} ms); given up", scanId_,
                         settings_.schedule.scanTimeoutNs / 1'000'000);
        }
        if (next != mode_ || scheduler_.blankReason() != metrics_.blankReason.load())
            enterMode(next, now);

        if (settings_.freeRunning) {
            if (mode_ == Mode::Scan)
                refreshScanFree(now);
            else
                refreshNirFree(mode_, now);
        } else if (mode_ == Mode::Scan) {
            refreshScan(now);
        } else {
            refreshNir(mode_, now);
        }
        ++refresh_;
    }
    // Shutdown: black projector, LEDs off.
    (void)dev_.display->blank();
    setLeds(false, clock_.nowNs());
}

} // namespace vl::service
