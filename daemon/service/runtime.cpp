// runtime.cpp
#include "daemon/service/runtime.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "hal/io/capture_dir.h"

namespace vl::service {

namespace {

hal::ExposureSettings nirExposure(const config::Config& c) {
    return {c.camera.nirExposureUs, c.camera.nirGain, c.camera.fps};
}
hal::ExposureSettings scanExposure(const config::Config& c) {
    return {c.camera.scanExposureUs, c.camera.scanGain, c.camera.fps};
}

// Settings that applyHot() handles; everything else rebuilds the runtime.
config::Config coldPart(config::Config c) {
    const config::Config d;
    c.log.level = d.log.level;
    c.metrics.intervalS = d.metrics.intervalS;
    c.display.maxOverlayAgeMs = d.display.maxOverlayAgeMs;
    const int ppc = c.schedule.pixelsPerCode;
    c.schedule = d.schedule;
    c.schedule.pixelsPerCode = ppc;
    c.pipeline.budgetMs = d.pipeline.budgetMs;
    c.pipeline.pairToleranceMs = d.pipeline.pairToleranceMs;
    c.camera.nirExposureUs = d.camera.nirExposureUs;
    c.camera.nirGain = d.camera.nirGain;
    c.camera.scanExposureUs = d.camera.scanExposureUs;
    c.camera.scanGain = d.camera.scanGain;
    c.gpio.ledSettleUs = d.gpio.ledSettleUs;
    c.classifier = d.classifier; // `veinlight segment` only: nothing of the daemon to rebuild
    return c;
}

} // namespace

bool Runtime::isHotChange(const config::Config& current, const config::Config& next) {
    return coldPart(current) == coldPart(next);
}

OutputSettings Runtime::outputSettings(const config::Config& c, bool calibrated) {
    OutputSettings s;
    s.maxOverlayAgeMs = c.display.maxOverlayAgeMs;
    s.ledSettleUs = c.gpio.ledSettleUs;
    s.nirExposure = nirExposure(c);
    s.scanExposure = scanExposure(c);
    s.cameraTimeoutMs = c.camera.timeoutMs;
    s.freeRunning = c.camera.sync == "free";
    s.readoutUs = c.camera.readoutUs;
    s.calibrated = calibrated;
    s.schedule.stillNs = int64_t{c.schedule.stillMs} * hal::kNsPerMs;
    s.schedule.rescanNs = static_cast<int64_t>(c.schedule.rescanS * 1e9);
    s.schedule.rescanAfterMoveNs = static_cast<int64_t>(c.schedule.rescanAfterMoveS * 1e9);
    s.schedule.motionThresholdPx = c.schedule.motionThresholdPx;
    s.schedule.scanOnStart = c.schedule.scanOnStart;
    s.schedule.scanTimeoutNs = int64_t{c.schedule.scanTimeoutMs} * hal::kNsPerMs;
    return s;
}

WorkerSettings Runtime::workerSettings(const config::Config& c) {
    WorkerSettings w;
    w.budgetMs = c.pipeline.budgetMs;
    w.pairToleranceNs = static_cast<int64_t>(c.pipeline.pairToleranceMs * 1e6);
    w.motionThresholdPx = c.schedule.motionThresholdPx;
    w.readoutNs = int64_t{c.camera.readoutUs} * 1000;
    return w;
}

Runtime::Runtime(Backends backends, std::unique_ptr<OverlayPipeline> pipeline,
                 const config::Config& config, hal::Clock& clock)
    : clock_(clock)
    , backends_(std::move(backends))
    , pipelineName_(pipeline ? pipeline->name() : "none")
    , plan_(backends_.scanLayout)
    , leftRing_(static_cast<size_t>(config.pipeline.ringSlots),
                [&](hal::FrameSlot& s) { s.image.create(backends_.left->size(), CV_8UC1); })
    , rightRing_(static_cast<size_t>(config.pipeline.ringSlots),
                 [&](hal::FrameSlot& s) { s.image.create(backends_.right->size(), CV_8UC1); })
    , overlayRing_(3, [&](OverlayFrame& f) { f.image.create(backends_.display->size(), CV_8UC3); })
    , nirExposure_(nirExposure(config)) {
    const cv::Size frameSize = backends_.left->size();
    const bool canProject = pipeline != nullptr;
    skinSettings_ = SkinStateSettings::fromConfig(config);
    if (config.metrics.recordScans)
        recordDir_ = (std::filesystem::path(config.metrics.stateDir) / "last-scan").string();
    if (backends_.calibrated) {
        scanner_ = std::make_unique<structured_light::SkinScanner>(backends_.rig, plan_.layout(),
                                                                   config.structuredLight);
        scanner_->prepare();
        if (config.pipeline.checkCalibration)
            calibrationMonitor_ = std::make_unique<CalibrationMonitor>(
                backends_.rig, config.pipeline.calibrationMaxEpipolarPx,
                config.pipeline.calibrationMaxProjectorPx, control_, metrics_,
                std::filesystem::path(config.metrics.stateDir) / "calibration-check.json",
                config.pipeline.calibration.empty()
                    ? std::string() // the simulator's truth: nothing to keep
                    : CalibrationMonitor::identityOf(config.pipeline.calibration));
    }
    scans_ = std::make_unique<ScanProcessor>(
        [this](const ScanImages& images) { return decodeScan(images); },
        static_cast<size_t>(plan_.patternCount()), frameSize);
    scans_->onResult([this](const ScanImages& images, const Expected<std::string>& r, double ms) {
        const uint32_t id = images.scanId;
        metrics_.lastScanProcessingMs.store(ms, std::memory_order_relaxed);
        if (r) {
            metrics_.scansCompleted.fetch_add(1, std::memory_order_relaxed);
            spdlog::info("scan {}: {} in {:.0f} ms", id, *r, ms);
            recordScan(images); // after the log line: the PNGs take a while
        } else {
            metrics_.scansFailed.fetch_add(1, std::memory_order_relaxed);
            spdlog::warn("scan {}: decoding failed, keeping the previous skin model: {}", id,
                         r.error().message);
        }
    });

    const int timeout = config.camera.timeoutMs;
    leftCapture_ = std::make_unique<CaptureThread>(
        "camera L", *backends_.left, leftRing_, metrics_.camera[0], frameSignal_, clock, timeout);
    rightCapture_ = std::make_unique<CaptureThread>(
        "camera R", *backends_.right, rightRing_, metrics_.camera[1], frameSignal_, clock, timeout);
    worker_ =
        std::make_unique<Worker>(leftRing_, rightRing_, overlayRing_, std::move(pipeline), plan_,
                                 frameSize, scans_.get(), timeline_, litTimeline_, skin_, metrics_,
                                 control_, frameSignal_, clock, workerSettings(config));
    OutputDevices dev;
    dev.display = backends_.display.get();
    dev.cameras = {backends_.left.get(), backends_.right.get()};
    dev.capture = {leftCapture_.get(), rightCapture_.get()};
    dev.gpio = backends_.gpio.get();
    dev.ledLine = backends_.ledLine;
    dev.triggerLine = backends_.triggerLine;
    output_ =
        std::make_unique<OutputThread>(dev, overlayRing_, plan_, timeline_, litTimeline_, control_,
                                       metrics_, clock, outputSettings(config, canProject));
}

Runtime::~Runtime() {
    stop();
}

void Runtime::recordScan(const ScanImages& images) const {
    if (recordDir_.empty())
        return;
    // Written beside the old one and swapped in, so that last-scan is always a whole capture.
    namespace fs = std::filesystem;
    const fs::path target(recordDir_);
    const fs::path fresh = target.string() + ".new";
    const fs::path old = target.string() + ".old";
    std::error_code ec;
    fs::remove_all(fresh, ec);
    io::CaptureWriter w(fresh);
    io::CalibFile calib;
    calib.left = backends_.rig.left;
    calib.right = backends_.rig.right;
    calib.leftToRight = backends_.rig.leftToRight;
    calib.projector = backends_.rig.projector;
    calib.leftToProjector = backends_.rig.leftToProjector;
    Status s = w.writeCalib(calib);
    if (s)
        s = w.writePatterns(plan_.layout());
    for (int i = 0; s && i < plan_.patternCount() && !scans_->cancelled(); ++i) {
        const auto id = plan_.layout().patternAt(i);
        s = w.writeGray(io::View::Left, id, images.left[static_cast<size_t>(i)]);
        if (s)
            s = w.writeGray(io::View::Right, id, images.right[static_cast<size_t>(i)]);
    }
    if (!s || scans_->cancelled()) {
        if (!s)
            spdlog::warn("scan {}: not recorded: {}", images.scanId, s.error().message);
        else if (scans_->superseded())
            spdlog::info(
                "scan {}: not recorded: a newer scan replaces it ({} keeps the one before)",
                images.scanId, target.string());
        fs::remove_all(fresh, ec);
        return;
    }
    fs::remove_all(old, ec);
    fs::rename(target, old, ec);
    ec.clear();
    fs::rename(fresh, target, ec);
    if (ec)
        spdlog::warn("scan {}: not recorded: {}: {}", images.scanId, target.string(), ec.message());
    else
        spdlog::info("scan {}: recorded as {}", images.scanId, target.string());
    fs::remove_all(old, ec);
}

Expected<std::string> Runtime::decodeScan(const ScanImages& images) {
    if (!scanner_)
        return Error::failed("no calibration: the scan cannot be decoded");
    auto model = scanner_->scan(images.left, images.right, skinSettings_.threads);
    // Before the skin is published (see calibration_monitor.h); a scan whose model failed still
    // shows whether the calibration holds, when its stripes decoded.
    using structured_light::ScanView;
    std::string calibration;
    if (calibrationMonitor_ && scanner_->viewDecoded(ScanView::Left)) {
        static const structured_light::DecodedView kNone;
        const bool right = scanner_->viewDecoded(ScanView::Right);
        calibration =
            "; " + calibrationMonitor_->check(images.scanId, scanner_->decoded(ScanView::Left),
                                              right ? scanner_->decoded(ScanView::Right) : kNone);
    }
    if (!model) {
        Error e = model.error();
        e.message += calibration;
        return e;
    }
    SkinStateReport built;
    auto state = buildSkinState(backends_.rig, *model, images.scanId, skinSettings_, &built);
    skin_.publish(state);
    const structured_light::ScanReport& rep = scanner_->report();
    return fmt::format("skin model of {} nodes from {} points (left decoded {}), skin under "
                       "{:.0f} % of the projector, median depth {:.1f} mm; decode {:.0f} ms "
                       "(both views), reconstruct {:.0f} ms, model {:.0f} ms, warps {:.0f} ms, "
                       "shading {:.0f} ms{}{}{}",
                       rep.modelNodes, scanner_->cloud().points.size(),
                       rep.reconstruction.leftDecoded, built.skinShare * 100.0,
                       state->medianDepthMm, rep.decodeMs, rep.reconstructMs, rep.modelMs,
                       built.warpMs, built.shadingMs,
                       !skinSettings_.shading ? " (off)"
                       : built.shadingBeside  ? " (beside the warps)"
                                              : "",
                       built.problems.empty() ? "" : "; " + built.problems, calibration);
}

void Runtime::start() {
    if (running_)
        return;
    running_ = true;
    leftCapture_->start(nirExposure_);
    rightCapture_->start(nirExposure_);
    worker_->start();
    output_->start();
}

void Runtime::stop() {
    if (!running_)
        return;
    running_ = false;
    // Output first: the projector goes black and the LEDs off before anything else stops.
    output_->stop();
    leftCapture_->stop();
    rightCapture_->stop();
    worker_->stop();
    if (!scans_->finish(std::chrono::milliseconds(1000))) {
        abandoned_ = true;
        spdlog::warn("stop: a skin scan is still being decoded; abandoned");
    }
}

void Runtime::applyHot(const config::Config& config) {
    output_->setSettings(outputSettings(config, std::string_view(pipelineName_) != "none"));
    worker_->setSettings(workerSettings(config));
}

} // namespace vl::service
