// calibration_monitor.cpp
#include "daemon/service/calibration_monitor.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "hal/io/atomic_file.h"

namespace vl::service {

CalibrationMonitor::CalibrationMonitor(const geometry::Rig& rig, double maxEpipolarPx,
                                       double maxProjectorPx, ControlState& control,
                                       RuntimeMetrics& metrics, std::filesystem::path verdictFile,
                                       std::string calibrationId)
    : rig_(rig)
    , params_(calibration::perScanCheckParams(maxEpipolarPx, maxProjectorPx))
    , control_(control)
    , metrics_(metrics)
    , verdictFile_(std::move(verdictFile))
    , calibrationId_(std::move(calibrationId)) {
    restore();
}

std::string CalibrationMonitor::identityOf(const std::filesystem::path& calibrationFile) {
    std::ifstream in(calibrationFile, std::ios::binary);
    if (!in)
        return {};
    std::stringstream text;
    text << in.rdbuf();
    const std::string bytes = text.str();
    uint64_t h = 14695981039346656037ull; // FNV-1a, 64 bit
    for (const char c : bytes) {
        h ^= static_cast<unsigned char>(c);
        h *= 1099511628211ull;
    }
    return fmt::format("{} bytes, fnv1a {:016x}", bytes.size(), h);
}

void CalibrationMonitor::publish(double epipolarPx, double projectorPx) {
    control_.calibrationHolds.store(holds_, std::memory_order_relaxed);
    metrics_.calibrationEpipolarPx.store(epipolarPx, std::memory_order_relaxed);
    metrics_.calibrationProjectorPx.store(projectorPx, std::memory_order_relaxed);
    metrics_.calibration.store(holds_ ? 1 : 2, std::memory_order_relaxed);
}

void CalibrationMonitor::restore() {
    if (verdictFile_.empty() || calibrationId_.empty())
        return;
    std::ifstream in(verdictFile_);
    if (!in)
        return; // none kept yet
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("calibration") ||
        !j["calibration"].is_string() || !j.contains("holds") || !j["holds"].is_boolean()) {
        spdlog::warn("{}: not a calibration verdict; ignored", verdictFile_.string());
        return;
    }
    if (j["calibration"].get<std::string>() != calibrationId_ || j["holds"].get<bool>())
        return; // another calibration file, or it held
    holds_ = false;
    const double epipolar = j.value("epipolar_px", 0.0), projector = j.value("projector_px", 0.0);
    publish(epipolar, projector);
    spdlog::error("the last skin scan found this calibration off (median epipolar {:.2f} px, "
                  "projector {:.2f} px; {}): no 3D veins and no 2D overlay off a scanned skin "
                  "until a scan finds it holding",
                  epipolar, projector, verdictFile_.string());
}

void CalibrationMonitor::keep(double epipolarPx, double projectorPx) const {
    if (verdictFile_.empty() || calibrationId_.empty())
        return;
    const nlohmann::ordered_json j = {{"calibration", calibrationId_},
                                      {"holds", holds_},
                                      {"epipolar_px", epipolarPx},
                                      {"projector_px", projectorPx}};
    if (Status s = io::writeFileAtomically(verdictFile_, j.dump(2) + "\n"); !s)
        spdlog::warn("calibration verdict not kept: {}", s.error().message);
}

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
        switch (m.kind) {
        case calibration::CheckMeasureKind::EpipolarLeftRight:
            epipolar = m.value();
            break;
        case calibration::CheckMeasureKind::EpipolarLeftProjector:
        case calibration::CheckMeasureKind::ProjectorReprojection:
            projector = std::max(projector, m.value());
            break;
        case calibration::CheckMeasureKind::PlaneFlatness: // a hand is no plane
            break;
        }
    }
    const bool was = holds_;
    holds_ = result->holds;
    publish(epipolar, projector);
    if (holds_ != was || !holds_)
        keep(epipolar, projector);
    if (!holds_) {
        spdlog::error("scan {}: the calibration does not hold: {} ({} points in both views): no "
                      "3D veins, the 2D overlay only on the scanned skin, until a scan finds it "
                      "holding; check with `veinlight calibrate check` on the recorded scan and "
                      "recalibrate",
                      scanId, result->reasonsLine(), result->stereoMatches);
    } else if (!was) {
        spdlog::info("scan {}: the calibration holds again: {}", scanId, result->summary());
    }
    return fmt::format("calibration {} (median epipolar {:.2f} px, projector {:.2f} px; {:.0f} ms)",
                       holds_ ? "holds" : "DOES NOT HOLD", epipolar, projector, ms);
}

} // namespace vl::service
