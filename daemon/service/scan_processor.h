// scan_processor.h - decodes completed skin scans on a thread of their own, so that the
// worker keeps producing overlays while a scan is turned into a skin model.
//
// One scan at a time: the worker hands a completed ScanImages over by swapping buffers
// (submit() fails, and the scan is counted as failed, if the previous one is still being
// decoded). The work itself is a function given at construction; its result is published
// through a callback on this thread.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "daemon/service/scan_collector.h"
#include "pipeline/base/expected.h"

namespace vl::service {

class ScanProcessor {
public:
    // Decodes one scan; returns a one-line summary for the log, or an error.
    using Work = std::function<Expected<std::string>(const ScanImages&)>;

    ScanProcessor(Work work, size_t patternCount, cv::Size frameSize);
    ~ScanProcessor();
    ScanProcessor(const ScanProcessor&) = delete;
    ScanProcessor& operator=(const ScanProcessor&) = delete;

    // Takes the images (by swapping buffers with `images`); false if still busy.
    bool submit(ScanImages& images);
    // Completed results: called on the processor's thread with (scanId, result, ms).
    void onResult(std::function<void(uint32_t, const Expected<std::string>&, double)> callback) {
        callback_ = std::move(callback);
    }

private:
    void run();
    Work work_;
    std::function<void(uint32_t, const Expected<std::string>&, double)> callback_;
    ScanImages job_;
    std::mutex mutex_;
    std::condition_variable cv_;
    bool busy_ = false;
    bool stop_ = false;
    std::thread thread_;
};

} // namespace vl::service
