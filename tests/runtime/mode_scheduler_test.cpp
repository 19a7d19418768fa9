// The mode state machine, driven by a fake clock (time is just an input).
#include <gtest/gtest.h>

#include "daemon/service/mode_scheduler.h"

namespace vl::service {
namespace {

constexpr int64_t kMs = 1'000'000;

class SchedulerTest : public ::testing::Test {
protected:
    SchedulerTest() {
        params.stillNs = 1000 * kMs;
        params.rescanNs = 10'000 * kMs;
        params.motionThresholdPx = 1.5;
        params.scanOnStart = true;
        params.scanTimeoutNs = 3000 * kMs;
    }
    // Advances the fake clock in 33 ms NIR frames with the given motion, returning the mode.
    Mode run(ModeScheduler& s, int64_t untilMs, double motionPx) {
        Mode m = s.mode();
        for (; nowMs < untilMs; nowMs += 33) {
            in.nowNs = nowMs * kMs;
            in.motionPx = motionPx;
            in.motionAtNs = nowMs * kMs;
            m = s.update(in);
        }
        return m;
    }
    ScheduleParams params;
    SchedulerInputs in;
    int64_t nowMs = 0;
};

TEST_F(SchedulerTest, StillHandGetsScannedAfterStillMs) {
    ModeScheduler s(params);
    EXPECT_EQ(run(s, 900, 0.2), Mode::Nir);
    EXPECT_EQ(run(s, 1100, 0.2), Mode::Scan);
    EXPECT_EQ(s.scansStarted(), 1u);
}

TEST_F(SchedulerTest, MovingHandIsNeverScanned) {
    ModeScheduler s(params);
    EXPECT_EQ(run(s, 20'000, 3.0), Mode::Nir);
    EXPECT_EQ(s.scansStarted(), 0u);
}

TEST_F(SchedulerTest, ScanEndsOnTheWorkersVerdictAndRescanWaitsRescanS) {
    ModeScheduler s(params);
    ASSERT_EQ(run(s, 1100, 0.0), Mode::Scan);
    s.scanEnded(ScanOutcome::Completed, nowMs * kMs);
    EXPECT_EQ(s.mode(), Mode::Nir);
    EXPECT_EQ(run(s, 1100 + 9000, 0.0), Mode::Nir) << "the last scan is fresh";
    EXPECT_EQ(run(s, 1100 + 10'200, 0.0), Mode::Scan) << "rescan_s elapsed";
}

TEST_F(SchedulerTest, HandThatMovedOffItsScanIsRescannedOnceStillAgain) {
    params.rescanAfterMoveNs = 3000 * kMs;
    ModeScheduler s(params);
    ASSERT_EQ(run(s, 1100, 0.0), Mode::Scan);
    s.scanEnded(ScanOutcome::Completed, nowMs * kMs);
    const int64_t endMs = nowMs;
    // The hand moves, then rests: the skin scan no longer fits it.
    EXPECT_EQ(run(s, endMs + 500, 3.0), Mode::Nir);
    in.skinStale = true;
    EXPECT_EQ(run(s, endMs + 2900, 0.0), Mode::Nir) << "no sooner than rescan_after_move";
    EXPECT_EQ(run(s, endMs + 3100, 0.0), Mode::Scan) << "still, and the scan is stale";
    EXPECT_EQ(s.scansStarted(), 2u);
    // Its scan fails: the next try waits for rescan_after_move again, and for stillness.
    s.scanEnded(ScanOutcome::Failed, nowMs * kMs);
    const int64_t failedMs = nowMs;
    EXPECT_EQ(run(s, failedMs + 2900, 0.0), Mode::Nir);
    EXPECT_EQ(run(s, failedMs + 3100, 0.0), Mode::Scan);
}

TEST_F(SchedulerTest, HandDriftingSlowlyOffItsScanIsNotScannedUntilItRests) {
    // The hand starts to move slowly: the skin goes stale while the frame-to-frame motion is
    // still below the threshold. The scan waits still_ms from then, not from the last fast
    // motion.
    params.rescanAfterMoveNs = 3000 * kMs;
    ModeScheduler s(params);
    ASSERT_EQ(run(s, 1100, 0.0), Mode::Scan);
    s.scanEnded(ScanOutcome::Completed, nowMs * kMs);
    const int64_t endMs = nowMs;
    EXPECT_EQ(run(s, endMs + 5000, 0.5), Mode::Nir);
    in.skinStale = true;
    EXPECT_EQ(run(s, endMs + 5900, 0.5), Mode::Nir) << "stale just now: not yet still";
    EXPECT_EQ(run(s, endMs + 6100, 0.5), Mode::Scan);
}

TEST_F(SchedulerTest, AScanAbandonedAfterAMoveIsRetriedOnceTheHandRests) {
    params.rescanAfterMoveNs = 3000 * kMs;
    ModeScheduler s(params);
    ASSERT_EQ(run(s, 1100, 0.0), Mode::Scan);
    s.scanEnded(ScanOutcome::Completed, nowMs * kMs);
    in.skinStale = true;
    const int64_t endMs = nowMs;
    ASSERT_EQ(run(s, endMs + 3100, 0.0), Mode::Scan);
    s.scanEnded(ScanOutcome::Abandoned, nowMs * kMs);
    const int64_t abandonedMs = nowMs;
    EXPECT_EQ(run(s, abandonedMs + 900, 0.0), Mode::Nir) << "still_ms again";
    EXPECT_EQ(run(s, abandonedMs + 1100, 0.0), Mode::Scan) << "without rescan_after_move";
}

TEST_F(SchedulerTest, MovedHandWaitsForRescanSWhenRescanAfterMoveIsOff) {
    params.rescanAfterMoveNs = 0;
    ModeScheduler s(params);
    ASSERT_EQ(run(s, 1100, 0.0), Mode::Scan);
    s.scanEnded(ScanOutcome::Completed, nowMs * kMs);
    in.skinStale = true;
    EXPECT_EQ(run(s, 1100 + 9000, 0.0), Mode::Nir);
    EXPECT_EQ(run(s, 1100 + 10'200, 0.0), Mode::Scan) << "rescan_s elapsed";
}

TEST_F(SchedulerTest, HandStillOnItsScanIsNotRescannedEarly) {
    params.rescanAfterMoveNs = 1000 * kMs;
    ModeScheduler s(params);
    ASSERT_EQ(run(s, 1100, 0.0), Mode::Scan);
    s.scanEnded(ScanOutcome::Completed, nowMs * kMs);
    in.skinStale = false;
    EXPECT_EQ(run(s, 1100 + 9000, 0.0), Mode::Nir) << "the scan still fits the hand";
    EXPECT_EQ(s.scansStarted(), 1u);
}

TEST_F(SchedulerTest, AbandonedScanNeedsANewStillWindow) {
    ModeScheduler s(params);
    ASSERT_EQ(run(s, 1100, 0.0), Mode::Scan);
    s.scanEnded(ScanOutcome::Abandoned, nowMs * kMs);
    EXPECT_EQ(s.mode(), Mode::Nir) << "the overlay returns at once";
    EXPECT_EQ(run(s, 1100 + 900, 0.0), Mode::Nir);
    EXPECT_EQ(run(s, 1100 + 1100, 0.0), Mode::Scan) << "retried once still again";
}

TEST_F(SchedulerTest, ScanTimesOut) {
    ModeScheduler s(params);
    ASSERT_EQ(run(s, 1100, 0.0), Mode::Scan);
    EXPECT_EQ(run(s, 1100 + 2900, 0.0), Mode::Scan);
    EXPECT_EQ(run(s, 1100 + 3100, 0.0), Mode::Nir);
    EXPECT_EQ(s.scansTimedOut(), 1u);
}

TEST_F(SchedulerTest, BlankWithoutHandCalibrationOrDevicesAndBackAfter) {
    ModeScheduler s(params);
    in.handPresent = false;
    EXPECT_EQ(run(s, 500, 0.0), Mode::Blank);
    EXPECT_EQ(s.blankReason(), BlankReason::NoHand);
    in.handPresent = true;
    EXPECT_EQ(run(s, 600, 0.0), Mode::Nir);
    EXPECT_EQ(run(s, 1500, 0.0), Mode::Nir) << "stillness counts from the hand's arrival";
    in.calibrated = false;
    EXPECT_EQ(run(s, 1600, 0.0), Mode::Blank);
    EXPECT_EQ(s.blankReason(), BlankReason::NoCalibration);
    in.calibrated = true;
    in.devicesOk = false;
    EXPECT_EQ(run(s, 1700, 0.0), Mode::Blank);
    EXPECT_EQ(s.blankReason(), BlankReason::DeviceLost);
}

TEST_F(SchedulerTest, LostDeviceEndsARunningScan) {
    ModeScheduler s(params);
    ASSERT_EQ(run(s, 1100, 0.0), Mode::Scan);
    in.devicesOk = false;
    EXPECT_EQ(run(s, 1200, 0.0), Mode::Blank);
    in.devicesOk = true;
    EXPECT_EQ(run(s, 1300, 0.0), Mode::Nir);
}

TEST_F(SchedulerTest, WithoutScanOnStartTheFirstScanWaitsRescanS) {
    params.scanOnStart = false;
    ModeScheduler s(params);
    EXPECT_EQ(run(s, 5000, 0.0), Mode::Nir);
    EXPECT_EQ(run(s, 10'100, 0.0), Mode::Scan);
}

} // namespace
} // namespace vl::service
