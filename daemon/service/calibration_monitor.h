// calibration_monitor.h - checks the calibration on every skin scan (pipeline.check_calibration),
// from the scan's own decoded stripes, and tells the worker and the status what it found.
//
// A device that was knocked, or whose camera or projector mount crept, keeps drawing veins
// where the old calibration puts them: 0.1 degree on a camera moves its epipolar lines by about
// 4 px and the 3D veins by millimetres, and nothing in the images looks wrong. The scans the
// daemon makes anyway (every rescan_s, and after each move) are what `veinlight calibrate
// check` measures on, so each is checked: the left-right epipolar distance, the left-projector
// epipolar distance and the projector reprojection of the points both cameras triangulate,
// limits on their medians (a hand's silhouette and hairs give a few wild points on every scan).
//
// Runs on the scan thread. The verdict reaches the worker through ControlState (written before
// the scan's skin is published, so a worker that sees the new skin sees its verdict) and the
// status through RuntimeMetrics. A scan the check cannot measure (too few decoded points)
// leaves the previous verdict: only a scan that finds the calibration holding clears "off".
//
// The verdict outlives the process: it is kept in a small file in the state folder with the
// identity of the calibration file it was found for, so that a device restarted (or reloaded)
// after a scan found its calibration off does not show the overlays that rest on it in the
// seconds before its first scan.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "daemon/service/control_state.h"
#include "daemon/service/runtime_metrics.h"
#include "pipeline/calibration/calibration_check.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/structured_light/decoded_view.h"

namespace vl::service {

class CalibrationMonitor {
public:
    // Medians in px: left-right epipolar; left-projector epipolar and projector reprojection.
    // `verdictFile`: where the verdict is kept for `calibrationId` (a digest of calib.yaml);
    // empty (either) = not kept. A kept "off" for this calibration is restored here.
    CalibrationMonitor(const geometry::Rig& rig, double maxEpipolarPx, double maxProjectorPx,
                       ControlState& control, RuntimeMetrics& metrics,
                       std::filesystem::path verdictFile = {}, std::string calibrationId = {});

    // The identity of a calibration file for the verdict file: its size and FNV-1a digest;
    // empty when it cannot be read.
    static std::string identityOf(const std::filesystem::path& calibrationFile);

    // Checks the scan `scanId`, publishes the verdict and logs it when it does not hold or
    // holds again; returns a phrase for the scan's log line.
    std::string check(uint32_t scanId, const structured_light::DecodedView& left,
                      const structured_light::DecodedView& right);

private:
    void publish(double epipolarPx, double projectorPx);
    void restore();
    void keep(double epipolarPx, double projectorPx) const;

    geometry::Rig rig_;
    calibration::CalibrationCheckParams params_;
    ControlState& control_;
    RuntimeMetrics& metrics_;
    std::filesystem::path verdictFile_;
    std::string calibrationId_;
    bool holds_ = true;
};

} // namespace vl::service
