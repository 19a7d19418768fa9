// scan_collector.h - gathers the frames of one skin scan as the worker receives them.
//
// Buffers for every pattern of both views are allocated once; frames are copied in by their
// trigger tag (so the pattern of a frame is known exactly), check frames are compared with the
// scan's first white to detect motion. A completed set is handed over by swapping buffers with
// the scan processor, so nothing is allocated per scan either.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "daemon/service/scan_plan.h"
#include "pipeline/tracking/global_motion.h"

namespace vl::service {

struct ScanImages {
    std::vector<cv::Mat> left, right; // GrayCodeLayout::patternAt order
    uint32_t scanId = 0;
    int64_t firstFrameNs = 0;
    int64_t lastFrameNs = 0;
};

class ScanCollector {
public:
    enum class Event { None, Completed, Abandoned };

    ScanCollector(const ScanPlan& plan, cv::Size frameSize, double motionThresholdPx);

    Event accept(const hal::TriggerTag& tag, const cv::Mat& left, const cv::Mat& right,
                 int64_t timestampNs);
    // The completed scan (valid after accept() returned Completed).
    ScanImages& images() { return images_; }
    [[nodiscard]] double lastCheckMotionPx() const { return lastCheckMotion_; }

private:
    void begin(uint32_t scanId);

    ScanPlan plan_;
    double motionThresholdPx_;
    ScanImages images_;
    std::vector<bool> have_;
    int received_ = 0;
    bool abandoned_ = false;
    bool finished_ = false;
    bool active_ = false;
    double lastCheckMotion_ = 0.0;
    tracking::GlobalMotionEstimator motion_;
};

} // namespace vl::service
