// scan_processor.cpp
#include "daemon/service/scan_processor.h"

#include <chrono>
#include <exception>
#include <sys/resource.h>
#include <unistd.h>

namespace vl::service {

ScanProcessor::ScanProcessor(Work work, size_t patternCount, cv::Size frameSize)
    : work_(std::move(work)) {
    job_.left.resize(patternCount);
    job_.right.resize(patternCount);
    for (size_t i = 0; i < patternCount; ++i) {
        job_.left[i].create(frameSize, CV_8UC1);
        job_.right[i].create(frameSize, CV_8UC1);
    }
    thread_ = std::thread([this] { run(); });
}

ScanProcessor::~ScanProcessor() {
    if (thread_.joinable() && finish(std::chrono::hours(1)))
        return;
}

bool ScanProcessor::finish(std::chrono::milliseconds timeout) {
    if (!thread_.joinable())
        return true;
    cancelled_ = true;
    std::unique_lock lock(mutex_);
    stop_ = true;
    cv_.notify_all();
    if (!cv_.wait_for(lock, timeout, [this] { return exited_; }))
        return false;
    lock.unlock();
    thread_.join();
    return true;
}

bool ScanProcessor::submit(ScanImages& images) {
    {
        std::lock_guard lock(mutex_);
        if (busy_)
            return false;
        std::swap(job_, images);
        busy_ = true;
        decoding_.store(true, std::memory_order_release);
    }
    cv_.notify_one();
    return true;
}

void ScanProcessor::supersede() {
    std::lock_guard lock(mutex_);
    if (busy_)
        superseded_.store(true, std::memory_order_relaxed);
}

void ScanProcessor::run() {
    // Decoding a scan takes a few hundred milliseconds of CPU: this thread yields to the
    // frame threads (nice is per thread on Linux).
    ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 10);
    for (;;) {
        {
            std::unique_lock lock(mutex_);
            cv_.wait(lock, [this] { return busy_ || stop_; });
            if (stop_) {
                exited_ = true;
                cv_.notify_all();
                return;
            }
        }
        const auto t0 = std::chrono::steady_clock::now();
        Expected<std::string> result = Error::failed("not run");
        try {
            result = work_(job_);
        } catch (const std::exception& e) {
            // The work is pipeline code that reports errors as values; an escaping exception
            // must still not cross this thread's boundary.
            result = Error::failed(std::string("scan decoding threw: ") + e.what());
        }
        decoding_.store(false, std::memory_order_release);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        if (callback_)
            callback_(job_, result, ms);
        std::lock_guard lock(mutex_);
        busy_ = false;
        superseded_.store(false, std::memory_order_relaxed);
        if (stop_) {
            exited_ = true;
            cv_.notify_all();
            return;
        }
    }
}

} // namespace vl::service
