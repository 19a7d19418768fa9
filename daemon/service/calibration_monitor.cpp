// calibration_monitor.cpp
#include "daemon/service/calibration_monitor.h"

#include <algorithm>
#include <chrono>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace vl::service {

CalibrationMonitor::CalibrationMonitor(const geometry::Rig& rig, double maxEpipolarPx,
                                       double maxProjectorPx, ControlState& control,
                                       RuntimeMetrics& metrics)
    : rig_(rig)
    , params_(calibration::perScanCheckParams(maxEpipolarPx, maxProjectorPx))
    , control_(control)
    , metrics_(metrics) {}

std::string CalibrationMonitor::check(uint32_t scanId, const structured_light::DecodedView& left,
                                      const structured_light::DecodedView& right) {
    const auto t0 = std::chrono::steady_clock::now();
    auto result = calibration::checkCalibration(rig_, left, right, params_);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!result)
        return fmt::format("calibration not checked ({}; the last verdict stands: {})",
                           result.error().message, holds_ ? "holds" : "does not hold");
    double epipolar = 0, projector = 0;
    for (const calibration::CheckMeasure& m : result->measures) {
        if (m.name == "epipolar left-right")
            epipolar = m.value();
        else if (m.unit == "px")
            projector = std::max(projector, m.value());
    }
    const bool was = holds_;
    holds_ = result->holds;
    control_.calibrationHolds.store(holds_, std::memory_order_relaxed);
    metrics_.calibrationEpipolarPx.store(epipolar, std::memory_order_relaxed);
    metrics_.calibrationProjectorPx.store(projector, std::memory_order_relaxed);
    metrics_.calibration.store(holds_ ? 1 : 2, std::memory_order_relaxed);
    if (!holds_) {
        std::string reasons;
        for (const std::string& r : result->reasons)
            reasons += (reasons.empty() ? "" : "; ") + r;
        spdlog::error("scan {}: the calibration does not hold: {} ({} points in both views): no "
                      "3D veins, the 2D overlay only on the scanned skin, until a scan finds it "
                      "holding; check with `veinlight calibrate check` on the recorded scan and "
                      "recalibrate",
                      scanId, reasons, result->stereoMatches);
    } else if (!was) {
        spdlog::info("scan {}: the calibration holds again: {}", scanId, result->summary());
    }
    return fmt::format("calibration {} (median epipolar {:.2f} px, projector {:.2f} px; {:.0f} ms)",
                       holds_ ? "holds" : "DOES NOT HOLD", epipolar, projector, ms);
}

} // namespace vl::service
