// capture_thread.cpp
#include "daemon/service/capture_thread.h"

#include <spdlog/spdlog.h>

namespace vl::service {

CaptureThread::CaptureThread(std::string name, hal::Camera& camera, Ring& ring,
                             CameraMetrics& metrics, std::atomic<uint32_t>& frameSignal,
                             hal::Clock& clock, int timeoutMs)
    : name_(std::move(name))
    , camera_(camera)
    , ring_(ring)
    , metrics_(metrics)
    , frameSignal_(frameSignal)
    , clock_(clock)
    , timeoutMs_(timeoutMs) {
    spare_.image.create(camera_.size(), CV_8UC1);
}

CaptureThread::~CaptureThread() {
    stop();
}

void CaptureThread::start(const hal::ExposureSettings& settings) {
    {
        std::lock_guard lock(exposureMutex_);
        exposure_ = settings;
    }
    stop_ = false;
    if (auto s = camera_.start(settings); !s) {
        spdlog::error("{}: cannot start {}: {}", name_, camera_.describe(), s.error().message);
        metrics_.healthy = false;
    } else {
        metrics_.healthy = true;
        spdlog::info("{}: started {}", name_, camera_.describe());
    }
    thread_ = std::thread([this] { run(); });
}

void CaptureThread::stop() {
    if (!thread_.joinable())
        return;
    stop_ = true;
    camera_.interrupt();
    thread_.join();
    camera_.stop();
}

void CaptureThread::rememberExposure(const hal::ExposureSettings& settings) {
    std::lock_guard lock(exposureMutex_);
    exposure_ = settings;
}

bool CaptureThread::restartCamera() {
    metrics_.restarts.fetch_add(1, std::memory_order_relaxed);
    spdlog::warn("{}: no frame for {} ms, restarting {} (attempt {}, next back-off {} ms)", name_,
                 timeoutMs_, camera_.describe(), metrics_.restarts.load(), backoffMs_);
    camera_.stop();
    hal::ExposureSettings settings;
    {
        std::lock_guard lock(exposureMutex_);
        settings = exposure_;
    }
    const int64_t until = clock_.nowNs() + backoffMs_ * hal::kNsPerMs;
    while (!stop_ && clock_.nowNs() < until)
        clock_.sleepUntil(std::min(until, clock_.nowNs() + 50 * hal::kNsPerMs));
    if (stop_)
        return false;
    backoffMs_ = std::min<int64_t>(backoffMs_ * 2, 5000);
    if (auto s = camera_.start(settings); !s) {
        spdlog::error("{}: restart failed: {}", name_, s.error().message);
        return false;
    }
    return true;
}

void CaptureThread::run() {
    int64_t lastFrameNs = clock_.nowNs();
    while (!stop_.load(std::memory_order_relaxed)) {
        hal::FrameSlot* slot = ring_.tryAcquire();
        hal::FrameSlot& target = slot ? *slot : spare_;
        auto r = camera_.capture(target, std::chrono::milliseconds(std::min(timeoutMs_, 200)));
        if (!r) {
            metrics_.errors.fetch_add(1, std::memory_order_relaxed);
            spdlog::error("{}: capture failed: {}", name_, r.error().message);
            metrics_.healthy = false;
            if (!restartCamera())
                continue;
            lastFrameNs = clock_.nowNs();
            continue;
        }
        const int64_t now = clock_.nowNs();
        if (*r == hal::CaptureStatus::Interrupted)
            continue;
        if (*r == hal::CaptureStatus::Timeout) {
            // A triggered camera that was not triggered is idle, not stalled.
            const bool expected = !camera_.isTriggered() ||
                                  lastTriggerNs_.load(std::memory_order_relaxed) > lastFrameNs;
            if (expected && now - lastFrameNs > int64_t{timeoutMs_} * hal::kNsPerMs) {
                metrics_.timeouts.fetch_add(1, std::memory_order_relaxed);
                metrics_.healthy = false;
                if (restartCamera())
                    lastFrameNs = clock_.nowNs();
            }
            continue;
        }
        lastFrameNs = now;
        backoffMs_ = 100;
        if (!metrics_.healthy.load(std::memory_order_relaxed)) {
            metrics_.healthy = true;
            spdlog::info("{}: frames flowing again", name_);
        }
        metrics_.captured.fetch_add(1, std::memory_order_relaxed);
        metrics_.lastFrameNs.store(now, std::memory_order_relaxed);
        metrics_.lastTag.store(target.meta.triggerTag, std::memory_order_relaxed);
        const int64_t previous = metrics_.lastTimestampNs.load(std::memory_order_relaxed);
        const int64_t dt = target.meta.timestampNs - previous;
        if (previous > 0 && dt > 0 && dt < hal::kNsPerS) {
            const int64_t p = metrics_.periodNs.load(std::memory_order_relaxed);
            metrics_.periodNs.store(p == 0 ? dt : p + (dt - p) / 8, std::memory_order_relaxed);
        }
        metrics_.lastTimestampNs.store(target.meta.timestampNs, std::memory_order_release);
        if (slot) {
            ring_.commit();
            frameSignal_.fetch_add(1, std::memory_order_release);
            frameSignal_.notify_one();
        } else {
            metrics_.ringFull.fetch_add(1, std::memory_order_relaxed);
        }
    }
}

} // namespace vl::service
