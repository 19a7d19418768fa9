// mode_scheduler.cpp
#include "daemon/service/mode_scheduler.h"

#include <algorithm>

namespace vl::service {

void ModeScheduler::noteMotion(const SchedulerInputs& in) {
    if (lastMotionNs_ < 0)
        lastMotionNs_ = in.nowNs; // stillness is counted from the first look at the hand
    if (in.motionAtNs != lastMeasureNs_) {
        lastMeasureNs_ = in.motionAtNs;
        // max: a measurement from before a scan ended must not move stillness back in time.
        if (in.motionPx > params_.motionThresholdPx)
            lastMotionNs_ = std::max(lastMotionNs_, in.motionAtNs);
    }
    // The skin going stale is motion too: a hand that starts to move slowly has drifted off
    // its scan before its frame-to-frame motion passes the threshold, and must not be scanned
    // in that instant, but once it rests again.
    if (in.skinStale && !skinStale_)
        lastMotionNs_ = std::max(lastMotionNs_, in.nowNs);
    skinStale_ = in.skinStale;
}

bool ModeScheduler::scanDue(const SchedulerInputs& in) const {
    const int64_t now = in.nowNs;
    if (lastScanNs_ < 0)
        return params_.scanOnStart || now - lastMotionNs_ >= params_.rescanNs;
    if (now - lastScanNs_ >= params_.rescanNs)
        return true;
    return in.skinStale && params_.rescanAfterMoveNs > 0 &&
           now - lastScanEndNs_ >= params_.rescanAfterMoveNs;
}

Mode ModeScheduler::update(const SchedulerInputs& in) {
    BlankReason reason = BlankReason::None;
    if (!in.calibrated)
        reason = BlankReason::NoCalibration;
    else if (!in.devicesOk)
        reason = BlankReason::DeviceLost;
    else if (!in.handPresent)
        reason = BlankReason::NoHand;

    if (reason != BlankReason::None) {
        // A scan cannot survive a lost device or a hand that left; it ends without result.
        mode_ = Mode::Blank;
        blankReason_ = reason;
        scanStartedNs_ = -1;
        lastMotionNs_ = in.nowNs; // stillness restarts when the hand comes back
        return mode_;
    }
    blankReason_ = BlankReason::None;

    if (mode_ == Mode::Scan) {
        if (in.nowNs - scanStartedNs_ > params_.scanTimeoutNs) {
            ++scansTimedOut_;
            scanEnded(ScanOutcome::Failed, in.nowNs);
        }
        return mode_;
    }

    noteMotion(in);
    mode_ = Mode::Nir;
    // Still = no motion for still_ms, and seen to be so: a measurement newer than the last
    // motion (or the end of the last scan) must exist.
    const bool still = in.nowNs - lastMotionNs_ >= params_.stillNs && in.motionAtNs > lastMotionNs_;
    if (still && scanDue(in)) {
        mode_ = Mode::Scan;
        scanStartedNs_ = in.nowNs;
        ++scansStarted_;
    }
    return mode_;
}

void ModeScheduler::scanEnded(ScanOutcome outcome, int64_t nowNs) {
    if (mode_ != Mode::Scan)
        return;
    mode_ = Mode::Nir;
    scanStartedNs_ = -1;
    // An abandoned scan (the hand moved) is retried once the hand rests, without the spacing
    // that keeps completed and failed ones apart.
    if (outcome != ScanOutcome::Abandoned)
        lastScanEndNs_ = nowNs;
    if (outcome == ScanOutcome::Completed)
        lastScanNs_ = nowNs;
    // After an abandoned or failed scan the hand must be still for a full still_ms again.
    lastMotionNs_ = nowNs;
}

} // namespace vl::service
