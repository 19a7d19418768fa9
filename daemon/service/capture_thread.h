// capture_thread.h - one thread per camera: capture into the next free ring slot, publish it,
// wake the worker. Never blocks on the worker: with every slot held, the frame is captured
// into a spare buffer and dropped (counted). A camera that stops delivering is restarted with
// back-off (100 ms doubling to 5 s), each attempt counted and logged, and keeps being retried:
// the service stays up and the display blanks meanwhile (the scheduler sees it unhealthy).
#pragma once

#include <atomic>
#include <mutex>
#include <string>
#include <thread>

#include "daemon/service/runtime_metrics.h"
#include "daemon/service/spsc_ring.h"
#include "hal/core/camera.h"
#include "hal/core/clock.h"

namespace vl::service {

class CaptureThread {
public:
    using Ring = SpscRing<hal::FrameSlot>;

    CaptureThread(std::string name, hal::Camera& camera, Ring& ring, CameraMetrics& metrics,
                  std::atomic<uint32_t>& frameSignal, hal::Clock& clock, int timeoutMs);
    ~CaptureThread();
    CaptureThread(const CaptureThread&) = delete;
    CaptureThread& operator=(const CaptureThread&) = delete;

    void start(const hal::ExposureSettings& settings);
    void stop();
    // From any thread: the exposure the camera is set to now (the output thread sets it on the
    // camera directly), used when the camera has to be restarted.
    void rememberExposure(const hal::ExposureSettings& settings);
    // The output thread tells when it last triggered (for stall detection of triggered cameras).
    void noteTrigger(int64_t timeNs) { lastTriggerNs_.store(timeNs, std::memory_order_relaxed); }

private:
    void run();
    bool restartCamera();

    std::string name_;
    hal::Camera& camera_;
    Ring& ring_;
    CameraMetrics& metrics_;
    std::atomic<uint32_t>& frameSignal_;
    hal::Clock& clock_;
    int timeoutMs_;

    std::thread thread_;
    std::atomic<bool> stop_{false};
    std::mutex exposureMutex_;
    hal::ExposureSettings exposure_;
    std::atomic<int64_t> lastTriggerNs_{0};
    hal::FrameSlot spare_; // receives frames while every ring slot is held
    int64_t backoffMs_ = 100;
};

} // namespace vl::service
