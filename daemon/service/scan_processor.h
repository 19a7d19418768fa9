// scan_processor.h - decodes completed skin scans on a thread of their own, so that the
// worker keeps producing overlays while a scan is turned into a skin model.
//
// One scan at a time: the worker hands a completed ScanImages over by swapping buffers.
// submit() fails while the previous scan is still being decoded or recorded; the worker then
// calls supersede(), which tells the long part of the work (the recording, which the newer
// scan replaces anyway) to give up, and tries again on its next frames. The work itself is a
// function given at construction; its result is published through a callback on this thread.
#pragma once

#include <atomic>
#include <chrono>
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
    // Asks the work to stop and waits for the thread to end, at most `timeout`. False if it
    // is still busy then (a decode cannot be interrupted): the processor, and everything the
    // work uses, must then be left alone until the process exits.
    bool finish(std::chrono::milliseconds timeout);
    // A newer scan is waiting: the running job's long work should give up early.
    void supersede();
    // Whether a submitted scan is still being decoded (its skin not yet published; the
    // recording after it does not count). Read it before the skin: once it is false, the
    // decoded skin is visible (release/acquire).
    [[nodiscard]] bool decoding() const { return decoding_.load(std::memory_order_acquire); }
    // For long work (writing a recording): whether to give up early (stopping, or superseded).
    [[nodiscard]] bool cancelled() const {
        return cancelled_.load(std::memory_order_relaxed) || superseded();
    }
    // Whether the running job was superseded by a newer scan (for the log).
    [[nodiscard]] bool superseded() const { return superseded_.load(std::memory_order_relaxed); }
    // Completed results: called on the processor's thread with the scan's images (valid during
    // the call), the result and the time it took.
    using Callback = std::function<void(const ScanImages&, const Expected<std::string>&, double)>;
    void onResult(Callback callback) { callback_ = std::move(callback); }

private:
    void run();
    Work work_;
    Callback callback_;
    ScanImages job_;
    std::mutex mutex_;
    std::condition_variable cv_;
    bool busy_ = false;
    bool stop_ = false;
    bool exited_ = false;
    std::atomic<bool> cancelled_{false};
    std::atomic<bool> superseded_{false}; // reset when the job ends
    std::atomic<bool> decoding_{false};   // from submit() until the work returns
    std::thread thread_;
};

} // namespace vl::service
