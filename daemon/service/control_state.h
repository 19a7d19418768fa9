// control_state.h - what the worker, the output thread and the scan thread tell each other,
// beyond the rings.
//
// Single writer per field (named in the comment); readers use the newest value each time
// they look, so relaxed/acquire-release atomics are enough.
#pragma once

#include <atomic>
#include <cstdint>

#include "daemon/service/mode.h"

namespace vl::service {

struct ControlState {
    // worker -> output thread (scheduler inputs)
    std::atomic<double> motionPx{0.0};
    std::atomic<int64_t> motionAtNs{0};
    std::atomic<bool> handPresent{false};
    std::atomic<int64_t> lastPairNs{0}; // when the worker last got a NIR pair
    // A skin scan exists and the hand has moved since it was taken: a new scan is wanted.
    std::atomic<bool> skinStale{false};
    // worker -> output thread: the outcome of scan `scanId`, packed (scanId << 8 | outcome),
    // outcome 1 = acquired (all frames in), 2 = abandoned (motion), 3 = failed.
    std::atomic<uint64_t> scanEvent{0};
    // output thread -> worker
    std::atomic<Mode> mode{Mode::Blank};
    std::atomic<uint32_t> scanId{0}; // the scan being shown (0 = none yet)
    // NIR frames exposed before this time saw the LEDs switching and are not used.
    std::atomic<int64_t> nirValidFromNs{0};
    // scan thread -> worker: the verdict of the newest scan that checked the calibration
    // (pipeline.check_calibration); false = it does not hold: no overlay that rests on it.
    std::atomic<bool> calibrationHolds{true};
};

inline constexpr uint64_t kScanAcquired = 1;
inline constexpr uint64_t kScanAbandoned = 2;
inline constexpr uint64_t kScanFailed = 3;

} // namespace vl::service
