// scan_collector.cpp
#include "daemon/service/scan_collector.h"

namespace vl::service {

ScanCollector::ScanCollector(const ScanPlan& plan, cv::Size frameSize, double motionThresholdPx)
    : plan_(plan)
    , motionThresholdPx_(motionThresholdPx)
    , motion_(frameSize) {
    const auto n = static_cast<size_t>(plan_.patternCount());
    images_.left.resize(n);
    images_.right.resize(n);
    for (size_t i = 0; i < n; ++i) {
        images_.left[i].create(frameSize, CV_8UC1);
        images_.right[i].create(frameSize, CV_8UC1);
    }
    have_.assign(n, false);
}

void ScanCollector::begin(uint32_t scanId) {
    images_.scanId = scanId;
    images_.firstFrameNs = 0;
    std::fill(have_.begin(), have_.end(), false);
    received_ = 0;
    abandoned_ = false;
    finished_ = false;
    active_ = true;
    lastCheckMotion_ = 0.0;
}

ScanCollector::Event ScanCollector::accept(const hal::TriggerTag& tag, const cv::Mat& left,
                                           const cv::Mat& right, int64_t timestampNs) {
    if (tag.scan != images_.scanId || (!active_ && !finished_))
        begin(tag.scan);
    if (abandoned_ || finished_)
        return Event::None; // the rest of a scan that is already decided
    if (images_.firstFrameNs == 0)
        images_.firstFrameNs = timestampNs;
    images_.lastFrameNs = timestampNs;

    if (tag.kind == hal::TriggerTag::Kind::Check) {
        if (!have_[0])
            return Event::None; // no reference yet (the first white was lost)
        const tracking::GlobalMotion m = motion_.compareToReference(left);
        lastCheckMotion_ = m.valid ? m.magnitudePx : 1e9;
        // A hand that turned between the patterns moves little at the view's middle; what the
        // shift leaves unexplained tells it apart (the decoded codes would mix two poses).
        if (!m.valid || m.magnitudePx > motionThresholdPx_ ||
            m.residual > tracking::kMaxTranslationResidual) {
            abandoned_ = true;
            return Event::Abandoned;
        }
        // The plan ends with a check: the scan is complete once that check passes with every
        // pattern in.
        if (received_ == plan_.patternCount()) {
            finished_ = true;
            active_ = false;
            return Event::Completed;
        }
        return Event::None;
    }
    const auto k = static_cast<size_t>(tag.pattern);
    if (k >= have_.size())
        return Event::None;
    if (left.size() != images_.left[k].size() || right.size() != images_.right[k].size())
        return Event::None;
    left.copyTo(images_.left[k]);
    right.copyTo(images_.right[k]);
    if (k == 0)
        motion_.setReference(left);
    if (!have_[k]) {
        have_[k] = true;
        ++received_;
    }
    return Event::None;
}

} // namespace vl::service
