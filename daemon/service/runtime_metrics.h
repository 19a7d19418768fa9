// runtime_metrics.h - the counters and histograms every thread of the runtime updates.
//
// Each field has one writer (the thread named in its comment) and is read by the metrics
// tick on the main thread; relaxed atomics suffice because no reader derives control
// decisions from the relation between two fields.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "daemon/service/latency_histogram.h"
#include "daemon/service/mode.h"

namespace vl::service {

struct CameraMetrics { // written by that camera's capture thread
    std::atomic<uint64_t> captured{0};
    std::atomic<uint64_t> ringFull{0}; // frames captured while the worker held every slot
    std::atomic<uint64_t> timeouts{0};
    std::atomic<uint64_t> errors{0};
    std::atomic<uint64_t> restarts{0};
    std::atomic<bool> healthy{false};
    std::atomic<int64_t> lastFrameNs{0};
    std::atomic<uint64_t> lastTag{0};
    std::atomic<int64_t> lastTimestampNs{0}; // exposure start of the newest frame
    std::atomic<int64_t> periodNs{0};        // smoothed frame period (free-running cameras)
};

struct RuntimeMetrics {
    std::array<CameraMetrics, 2> camera; // left, right

    // worker
    std::atomic<uint64_t> pairs{0};
    std::atomic<uint64_t> pairsDropped{0};
    std::atomic<uint64_t> unpaired{0};
    std::atomic<uint64_t> processed{0};
    std::atomic<uint64_t> budgetOverruns{0};
    std::atomic<uint64_t> overlayRingFull{0};
    std::atomic<uint64_t> fallbackPlane{0}; // frames shown with the 2D plane overlay
    std::atomic<uint64_t> stereoFull{0};    // ... with 3D veins from a full reconstruction
    std::atomic<uint64_t> stereoTracked{0}; // ... with 3D veins moved by the tracker
    std::atomic<uint64_t> stereoOffScan{0}; // ... of them, the hand off its skin scan
    // ... of those, the frames first followed from a late skin's own scan pair
    std::atomic<uint64_t> stereoFromScanPair{0};
    // Frames drawn from 3D (full or tracked) held steady by the vote over the earlier ones
    std::atomic<uint64_t> stereoSteady{0};
    // Frames of the 2D overlay drawn through the scanned skin moved with the hand
    std::atomic<uint64_t> fallbackFollowed{0};
    std::atomic<uint64_t> overlayWithheld{0}; // black: nothing may be drawn (calibration off)
    std::atomic<uint64_t> pipelineErrors{0};
    std::atomic<uint64_t> nirFramesLitByProjector{0}; // free-running: dropped, overlay in them
    std::atomic<uint64_t> scansAcquired{0};           // every pattern of both views in (worker)
    std::atomic<uint64_t> scansCompleted{0}; // ... and decoded into a skin model (scan thread)
    std::atomic<uint64_t> scansAbandoned{0};
    std::atomic<uint64_t> scansFailed{0};
    std::atomic<double> lastScanAcquisitionMs{0.0};
    std::atomic<double> lastScanProcessingMs{0.0};
    std::atomic<double> motionPx{0.0};
    std::atomic<bool> handPresent{false};
    // The newest skin scan against the hand: 0 none yet, 1 fits it, 2 the hand has moved off
    // it (the 2D overlay until the next scan).
    std::atomic<uint8_t> skinFit{0};
    // The newest calibration check (scan thread): 0 none yet, 1 holds, 2 does not hold; the
    // medians of its left-right epipolar distance and of the worse projector measure, px.
    std::atomic<uint8_t> calibration{0};
    std::atomic<double> calibrationEpipolarPx{0.0};
    std::atomic<double> calibrationProjectorPx{0.0};
    LatencyHistogram workerUs;

    // output thread
    std::atomic<uint64_t> refreshes{0};
    std::atomic<uint64_t> overlaysShown{0};
    std::atomic<uint64_t> staleBlanks{0}; // refreshes blanked because the overlay was too old
    std::atomic<uint64_t> triggers{0};
    std::atomic<uint64_t> triggersSkipped{0}; // cameras still busy with earlier triggers
    std::atomic<uint64_t> displayErrors{0};
    std::atomic<uint64_t> patternsShown{0};
    std::atomic<int64_t> firstOverlayNs{0}; // when the first overlay reached the display
    std::atomic<int64_t> lastOverlayNs{0};
    std::atomic<Mode> mode{Mode::Blank};
    std::atomic<BlankReason> blankReason{BlankReason::Starting};
    LatencyHistogram latencyUs; // capture (exposure start) -> on screen (vblank)
    // The LED line as the GPIO backend reports it (hal::Gpio::timing), after each switch.
    std::atomic<bool> ledsOn{false};
    std::atomic<uint64_t> ledSwitches{0};
    std::atomic<int64_t> ledLastSwitchNs{0}; // when the line took the level, CLOCK_MONOTONIC
    std::atomic<int64_t> ledMaxSetNs{0};     // the slowest switch of the line so far
};

} // namespace vl::service
