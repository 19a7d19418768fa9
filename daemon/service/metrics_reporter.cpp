// metrics_reporter.cpp
#include "daemon/service/metrics_reporter.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace vl::service {

MetricsReporter::MetricsReporter(RuntimeMetrics& metrics)
    : metrics_(&metrics) {}

void MetricsReporter::reset(RuntimeMetrics& metrics) {
    metrics_ = &metrics;
    workerBefore_ = {};
    latencyBefore_ = {};
    capturedBefore_[0] = capturedBefore_[1] = 0;
    processedBefore_ = shownBefore_ = refreshesBefore_ = 0;
}

MetricsSnapshot MetricsReporter::sample(double intervalS) {
    RuntimeMetrics& m = *metrics_;
    MetricsSnapshot s;
    s.intervalS = intervalS;
    const double dt = intervalS > 0 ? intervalS : 1.0;
    for (int i = 0; i < 2; ++i) {
        s.captured[i] = m.camera[static_cast<size_t>(i)].captured.load();
        s.captureFps[i] = static_cast<double>(s.captured[i] - capturedBefore_[i]) / dt;
        capturedBefore_[i] = s.captured[i];
        s.restarts += m.camera[static_cast<size_t>(i)].restarts.load();
        s.drops += m.camera[static_cast<size_t>(i)].ringFull.load();
    }
    s.processed = m.processed.load();
    s.processedFps = static_cast<double>(s.processed - processedBefore_) / dt;
    processedBefore_ = s.processed;
    s.shown = m.overlaysShown.load();
    s.shownFps = static_cast<double>(s.shown - shownBefore_) / dt;
    shownBefore_ = s.shown;

    const auto w = m.workerUs.snapshot();
    s.workerP50Ms = LatencyHistogram::percentile(w, workerBefore_, 0.50) * 1e-3;
    s.workerP95Ms = LatencyHistogram::percentile(w, workerBefore_, 0.95) * 1e-3;
    s.workerP99Ms = LatencyHistogram::percentile(w, workerBefore_, 0.99) * 1e-3;
    workerBefore_ = w;
    const auto l = m.latencyUs.snapshot();
    s.latencyP50Ms = LatencyHistogram::percentile(l, latencyBefore_, 0.50) * 1e-3;
    s.latencyP99Ms = LatencyHistogram::percentile(l, latencyBefore_, 0.99) * 1e-3;
    latencyBefore_ = l;

    s.drops += m.pairsDropped.load() + m.unpaired.load() + m.overlayRingFull.load();
    s.budgetOverruns = m.budgetOverruns.load();
    s.stereoFull = m.stereoFull.load();
    s.stereoTracked = m.stereoTracked.load();
    s.stereoOffScan = m.stereoOffScan.load();
    s.stereoFromScanPair = m.stereoFromScanPair.load();
    s.stereoSteady = m.stereoSteady.load();
    s.fallbackFollowed = m.fallbackFollowed.load();
    s.fallback2d = m.fallbackPlane.load();
    s.withheld = m.overlayWithheld.load();
    s.staleBlanks = m.staleBlanks.load();
    s.scansCompleted = m.scansCompleted.load();
    s.scansAbandoned = m.scansAbandoned.load();
    s.scansFailed = m.scansFailed.load();
    s.lastScanAcquisitionMs = m.lastScanAcquisitionMs.load();
    s.lastScanProcessingMs = m.lastScanProcessingMs.load();
    s.mode = modeName(m.mode.load());
    s.blankReason = blankReasonName(m.blankReason.load());
    s.motionPx = m.motionPx.load();
    s.handPresent = m.handPresent.load();
    static constexpr const char* kSkin[] = {"none", "fits", "moved"};
    s.skin = kSkin[std::min<size_t>(m.skinFit.load(), 2)];
    static constexpr const char* kCalibration[] = {"unchecked", "holds", "off"};
    s.calibration = kCalibration[std::min<size_t>(m.calibration.load(), 2)];
    s.calibrationEpipolarPx = m.calibrationEpipolarPx.load();
    s.calibrationProjectorPx = m.calibrationProjectorPx.load();
    const uint64_t refreshes = m.refreshes.load();
    s.refreshHz = static_cast<double>(refreshes - refreshesBefore_) / dt;
    refreshesBefore_ = refreshes;
    s.displayErrors = m.displayErrors.load();
    s.ledsOn = m.ledsOn.load();
    s.ledSwitches = m.ledSwitches.load();
    s.ledMaxSwitchUs = static_cast<double>(m.ledMaxSetNs.load()) * 1e-3;
    return s;
}

namespace {
double orZero(double v) {
    return std::isfinite(v) ? v : 0.0;
}
} // namespace

std::string MetricsReporter::logLine(const MetricsSnapshot& s) {
    return fmt::format(
        "metrics: mode={}{} captured={}/{} processed={} shown={} fps cap={:.1f}/{:.1f} "
        "proc={:.1f} shown={:.1f} worker_ms p50={:.1f} p95={:.1f} p99={:.1f} latency_ms "
        "p50={:.1f} p99={:.1f} drops={} overruns={} stale={} restarts={} overlay "
        "3d={} tracked={} off_scan={} from_scan_pair={} steady={} fallback_2d={} followed={} "
        "withheld={} scans ok={} abandoned={} failed={} skin={} calibration={} motion_px={:.2f} "
        "hand={} "
        "display_hz={:.1f} display_errors={} leds={} led_switches={} led_switch_us_max={:.0f}",
        s.mode, s.blankReason.empty() ? "" : "(" + s.blankReason + ")", s.captured[0],
        s.captured[1], s.processed, s.shown, s.captureFps[0], s.captureFps[1], s.processedFps,
        s.shownFps, orZero(s.workerP50Ms), orZero(s.workerP95Ms), orZero(s.workerP99Ms),
        orZero(s.latencyP50Ms), orZero(s.latencyP99Ms), s.drops, s.budgetOverruns, s.staleBlanks,
        s.restarts, s.stereoFull, s.stereoTracked, s.stereoOffScan, s.stereoFromScanPair,
        s.stereoSteady, s.fallback2d, s.fallbackFollowed, s.withheld, s.scansCompleted,
        s.scansAbandoned, s.scansFailed, s.skin, s.calibration, s.motionPx,
        s.handPresent ? "yes" : "no", s.refreshHz, s.displayErrors, s.ledsOn ? "on" : "off",
        s.ledSwitches, s.ledMaxSwitchUs);
}

std::string MetricsReporter::statusLine(const MetricsSnapshot& s) {
    return fmt::format("{}{} {:.1f} fps, overlay {:.1f} fps, latency {:.0f} ms", s.mode,
                       s.blankReason.empty() ? "" : " (" + s.blankReason + ")", s.processedFps,
                       s.shownFps, orZero(s.latencyP50Ms));
}

std::string MetricsReporter::statusJson(const MetricsSnapshot& s, const std::string& pipeline,
                                        const std::string& problem) {
    nlohmann::json j;
    j["mode"] = s.mode;
    j["blank_reason"] = s.blankReason;
    j["problem"] = problem;
    j["pipeline"] = pipeline;
    j["capture_fps_left"] = s.captureFps[0];
    j["capture_fps_right"] = s.captureFps[1];
    j["processed_fps"] = s.processedFps;
    j["shown_fps"] = s.shownFps;
    j["worker_ms_p50"] = orZero(s.workerP50Ms);
    j["worker_ms_p95"] = orZero(s.workerP95Ms);
    j["worker_ms_p99"] = orZero(s.workerP99Ms);
    j["latency_ms_p50"] = orZero(s.latencyP50Ms);
    j["latency_ms_p99"] = orZero(s.latencyP99Ms);
    j["frames_captured_left"] = s.captured[0];
    j["frames_captured_right"] = s.captured[1];
    j["frames_processed"] = s.processed;
    j["frames_shown"] = s.shown;
    j["drops"] = s.drops;
    j["budget_overruns"] = s.budgetOverruns;
    j["stale_blanks"] = s.staleBlanks;
    j["overlay_frames_3d"] = s.stereoFull;
    j["overlay_frames_tracked"] = s.stereoTracked;
    j["overlay_frames_tracked_off_scan"] = s.stereoOffScan;
    j["overlay_frames_from_scan_pair"] = s.stereoFromScanPair;
    j["overlay_frames_steady"] = s.stereoSteady;
    j["overlay_frames_2d_fallback"] = s.fallback2d;
    j["overlay_frames_2d_followed"] = s.fallbackFollowed;
    j["overlay_frames_withheld"] = s.withheld;
    j["camera_restarts"] = s.restarts;
    j["scans_completed"] = s.scansCompleted;
    j["scans_abandoned"] = s.scansAbandoned;
    j["scans_failed"] = s.scansFailed;
    j["last_scan_acquisition_ms"] = s.lastScanAcquisitionMs;
    j["last_scan_processing_ms"] = s.lastScanProcessingMs;
    j["motion_px"] = s.motionPx;
    j["hand_present"] = s.handPresent;
    j["skin"] = s.skin;
    j["calibration"] = s.calibration;
    j["calibration_epipolar_px"] = s.calibrationEpipolarPx;
    j["calibration_projector_px"] = s.calibrationProjectorPx;
    j["display_refresh_hz"] = s.refreshHz;
    j["display_errors"] = s.displayErrors;
    j["leds_on"] = s.ledsOn;
    j["led_switches"] = s.ledSwitches;
    j["led_switch_us_max"] = s.ledMaxSwitchUs;
    return j.dump(2) + "\n";
}

} // namespace vl::service
