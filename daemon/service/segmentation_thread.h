// segmentation_thread.h - one view's segmentation on a thread of its own, for the stereo
// overlay: the right view is segmented here while the worker segments the left one, which
// halves the segmentation's share of a full 3D frame on the device's cores. With
// `threaded` false (one core) the same object segments on the caller's thread, in wait(), so
// the caller has one code path for both.
//
// The thread lives as long as the object (started once, not per frame) and hands work over
// through two semaphores, so a frame allocates nothing and nothing throws across the thread's
// boundary: an exception inside the segmentation comes back as the frame's Status.
//
//   SegmentationThread right(params, {.mask = false}, true);
//   right.start(rightImage);          // the image must stay valid until wait() returns
//   ... segment the left view ...
//   if (Status s = right.wait(); s) use(right.result());
#pragma once

#include <atomic>
#include <semaphore>
#include <thread>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/segmentation/segmenter.h"

namespace vl::service {

class SegmentationThread {
public:
    // `outputs`: what each frame renders besides the graph (segmenter.h).
    explicit SegmentationThread(const segmentation::SegmentationParams& params,
                                segmentation::SegmentationOutputs outputs = {},
                                bool threaded = true);
    ~SegmentationThread(); // stops the thread (after the running frame) and joins it
    SegmentationThread(const SegmentationThread&) = delete;
    SegmentationThread& operator=(const SegmentationThread&) = delete;

    // Starts segmenting `image` (one frame at a time: wait() before the next start()).
    void start(const cv::Mat& image);
    // Waits for the frame started last and returns how it went.
    Status wait();
    // Gives up the frame started last, if any: on a thread, waits for it to finish (after this
    // the image is no longer read); inline, drops it unsegmented. For a caller that leaves the
    // frame early (an exception on its side) and is about to release the image.
    void abandon();
    // The view's shading map for the frames from the next start() on (Segmenter::setShading);
    // between frames only (not between start() and wait()).
    void setShading(const cv::Mat1f& shading) { segmenter_.setShading(shading); }
    // Valid after a successful wait() until the next start().
    [[nodiscard]] const segmentation::SegmentationResult& result() const { return result_; }

private:
    void run();
    void segment(); // one frame: *image_ -> result_, status_

    segmentation::Segmenter segmenter_;
    segmentation::SegmentationResult result_;
    segmentation::SegmentationOutputs outputs_;
    const cv::Mat* image_ = nullptr; // written before go_ is released, read after
    Status status_;
    std::binary_semaphore go_{0}, done_{0};
    std::atomic<bool> stop_{false};
    bool busy_ = false;  // start() called, wait() not yet (the caller's thread only)
    std::thread thread_; // not started when not threaded
};

} // namespace vl::service
