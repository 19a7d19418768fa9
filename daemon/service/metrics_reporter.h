// metrics_reporter.h - every metrics.interval_s: one log line, status.json, and STATUS= for
// systemd, from the runtime's counters.
#pragma once

#include <string>

#include "daemon/service/latency_histogram.h"
#include "daemon/service/runtime_metrics.h"

namespace vl::service {

struct MetricsSnapshot {
    double intervalS = 0;
    double captureFps[2] = {0, 0};
    double processedFps = 0;
    double shownFps = 0;
    double workerP50Ms = 0, workerP95Ms = 0, workerP99Ms = 0;
    double latencyP50Ms = 0, latencyP99Ms = 0;
    uint64_t captured[2] = {0, 0};
    uint64_t processed = 0, shown = 0;
    uint64_t drops = 0;          // ring-full + superseded pairs + unpaired + overlay ring full
    uint64_t budgetOverruns = 0; // since start
    uint64_t stereoFull = 0, stereoTracked = 0, fallback2d = 0; // frames by overlay, since start
    uint64_t stereoOffScan = 0; // of the tracked ones, followed off the skin scan
    // Of those, the frames that reconstructed the scan's own pair (a skin that arrived after the
    // hand had moved): one per such scan.
    uint64_t stereoFromScanPair = 0;
    // Of the 3D frames (full and tracked), those held steady by the vote over the earlier ones.
    uint64_t stereoSteady = 0;
    // Of the 2D overlay's frames, those drawn through the scanned skin moved with the hand.
    uint64_t fallbackFollowed = 0;
    uint64_t withheld = 0; // black frames: nothing could be drawn safely (calibration off)
    uint64_t staleBlanks = 0;
    uint64_t restarts = 0;
    uint64_t scansCompleted = 0, scansAbandoned = 0, scansFailed = 0;
    double lastScanAcquisitionMs = 0, lastScanProcessingMs = 0;
    std::string mode;
    std::string blankReason;
    double motionPx = 0;
    bool handPresent = false;
    std::string skin;        // "none", "fits", "moved": the newest skin scan against the hand
    std::string calibration; // "unchecked", "holds", "off": the newest scan's calibration check
    double calibrationEpipolarPx = 0, calibrationProjectorPx = 0; // its medians
    double refreshHz = 0;       // projector refreshes (flips) per second
    uint64_t displayErrors = 0; // since start
    bool ledsOn = false;
    uint64_t ledSwitches = 0;
    double ledMaxSwitchUs = 0; // slowest LED switch (GPIO call) so far
};

class MetricsReporter {
public:
    explicit MetricsReporter(RuntimeMetrics& metrics);
    // The figures since the previous call (rates and percentiles) and since start (counts).
    MetricsSnapshot sample(double intervalS);
    void reset(RuntimeMetrics& metrics); // a new runtime

    static std::string logLine(const MetricsSnapshot& s);
    static std::string statusLine(const MetricsSnapshot& s); // for systemd STATUS=
    static std::string statusJson(const MetricsSnapshot& s, const std::string& pipeline,
                                  const std::string& problem);

private:
    RuntimeMetrics* metrics_;
    LatencyHistogram::Counts workerBefore_{}, latencyBefore_{};
    uint64_t capturedBefore_[2] = {0, 0};
    uint64_t processedBefore_ = 0, shownBefore_ = 0, refreshesBefore_ = 0;
};

} // namespace vl::service
