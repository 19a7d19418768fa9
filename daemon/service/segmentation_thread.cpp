// segmentation_thread.cpp
#include "daemon/service/segmentation_thread.h"

#include <exception>
#include <string>

namespace vl::service {

SegmentationThread::SegmentationThread(const segmentation::SegmentationParams& params,
                                       segmentation::SegmentationOutputs outputs, bool threaded)
    : segmenter_(params)
    , outputs_(outputs) {
    if (threaded)
        thread_ = std::thread([this] { run(); });
}

SegmentationThread::~SegmentationThread() {
    if (!thread_.joinable())
        return;
    if (busy_)
        done_.acquire();
    stop_.store(true, std::memory_order_relaxed);
    go_.release(); // the semaphore orders the store before the thread's load
    thread_.join();
}

void SegmentationThread::start(const cv::Mat& image) {
    if (busy_ && thread_.joinable())
        done_.acquire(); // the caller skipped wait(): finish that frame first
    image_ = &image;
    busy_ = true;
    if (thread_.joinable())
        go_.release();
}

Status SegmentationThread::wait() {
    if (!busy_)
        return Error::failed("segmentation thread: wait() without start()");
    if (thread_.joinable())
        done_.acquire();
    else
        segment();
    busy_ = false;
    return status_;
}

void SegmentationThread::abandon() {
    if (busy_ && thread_.joinable())
        done_.acquire();
    busy_ = false;
}

void SegmentationThread::segment() {
    try {
        status_ = segmenter_.run(*image_, cv::Mat(), result_, outputs_);
    } catch (const std::exception& e) {
        status_ = Error::failed(std::string("segmentation: ") + e.what());
    }
}

void SegmentationThread::run() {
    for (;;) {
        go_.acquire();
        if (stop_.load(std::memory_order_relaxed))
            return;
        segment();
        done_.release();
    }
}

} // namespace vl::service
