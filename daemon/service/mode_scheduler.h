// mode_scheduler.h - decides the mode from what the worker sees, with time as an input.
//
// Pure logic (no threads, no clock of its own), so tests drive it with a fake clock. The
// output thread calls update() once per projector refresh and carries out the result.
//
//   BLANK  <- no calibration, a device lost, or no hand in view (checked first, always)
//   NIR    <- otherwise, and after every scan (finished, failed or abandoned)
//   SCAN   <- in NIR, when the hand has been still for still_ms and a scan is due
//             (none yet and scan_on_start, or the last one older than rescan_s, or the hand
//             has moved off the last one and rescan_after_move_s have passed since a scan
//             last ended: the 3D overlay comes back once the hand rests in its new place)
// A scan ends when the worker reports it complete, failed or abandoned (motion seen on the
// scan's check frames), or when it exceeds scan_timeout_ms.
#pragma once

#include <cstdint>

#include "daemon/service/mode.h"

namespace vl::service {

struct ScheduleParams {
    int64_t stillNs = 1'500'000'000;
    int64_t rescanNs = 30'000'000'000;
    // The soonest a scan follows the end of the last completed or failed one when the hand has
    // moved off the skin scan; 0 = a moved hand waits for rescanNs. Spaces out the scans (each
    // interrupts the overlay) when the hand moves often or its scans keep failing; after an
    // abandoned scan the hand only has to rest for stillNs again.
    int64_t rescanAfterMoveNs = 5'000'000'000;
    double motionThresholdPx = 1.5;
    bool scanOnStart = true;
    int64_t scanTimeoutNs = 4'000'000'000;
};

struct SchedulerInputs {
    int64_t nowNs = 0;
    bool calibrated = true;
    bool devicesOk = true;
    bool handPresent = true;
    // The newest motion measurement between consecutive NIR frames, and its time.
    double motionPx = 0.0;
    int64_t motionAtNs = 0;
    // A skin scan exists and the hand has moved since it was taken (the worker's verdict).
    bool skinStale = false;
};

enum class ScanOutcome { Completed, Failed, Abandoned };

class ModeScheduler {
public:
    explicit ModeScheduler(const ScheduleParams& params)
        : params_(params) {}
    void setParams(const ScheduleParams& params) { params_ = params; }

    // Feeds the newest inputs; returns the mode to be in from now on.
    Mode update(const SchedulerInputs& in);
    // The worker's verdict on the running scan.
    void scanEnded(ScanOutcome outcome, int64_t nowNs);

    [[nodiscard]] Mode mode() const { return mode_; }
    [[nodiscard]] BlankReason blankReason() const { return blankReason_; }
    [[nodiscard]] int64_t scanStartedNs() const { return scanStartedNs_; }
    [[nodiscard]] bool hasScanned() const { return lastScanNs_ >= 0; }
    [[nodiscard]] uint64_t scansStarted() const { return scansStarted_; }
    [[nodiscard]] uint64_t scansTimedOut() const { return scansTimedOut_; }

private:
    [[nodiscard]] bool scanDue(const SchedulerInputs& in) const;
    void noteMotion(const SchedulerInputs& in);

    ScheduleParams params_;
    Mode mode_ = Mode::Blank;
    BlankReason blankReason_ = BlankReason::Starting;
    int64_t lastMotionNs_ = -1; // last time motion above threshold was seen (or the start)
    int64_t lastMeasureNs_ = -1;
    bool skinStale_ = false;     // the last input's skinStale
    int64_t lastScanNs_ = -1;    // last completed scan
    int64_t lastScanEndNs_ = -1; // last completed or failed scan's end
    int64_t scanStartedNs_ = -1;
    uint64_t scansStarted_ = 0;
    uint64_t scansTimedOut_ = 0;
};

} // namespace vl::service
