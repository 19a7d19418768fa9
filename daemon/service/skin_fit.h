// skin_fit.h - whether the hand is still where the newest skin scan saw it (the worker's
// verdict, frame by frame; only then is the scanned skin used, else the 2D overlay is drawn
// and a new scan is asked for).
//
// The reference is the last NIR frame before the scan began: the scan itself is abandoned when
// the hand moves during it (its check frames), so that frame shows the hand where the skin was
// scanned, and motion while the scan is decoded (a second or two) is seen too. A skin whose
// scan had no such frame (the first frame of NIR after an uninterrupted scan sequence, a skin
// from elsewhere) takes the first NIR frame after it arrives. Once the hand has moved by more
// than kSkinMotionPx (or a frame cannot be measured) the skin stays stale until the next scan.
//
// No allocation per frame: the estimators' buffers are made once and swapped.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "pipeline/tracking/global_motion.h"

namespace vl::service {

class SkinFit {
public:
    static constexpr double kSkinMotionPx = 3.0;

    explicit SkinFit(cv::Size frameSize);

    // Every NIR frame the worker analyses (the left view), before judge().
    void nirFrame(const cv::Mat& left);
    // The first frame of scan `scanId` arrived: the last NIR frame becomes its reference.
    void scanStarted(uint32_t scanId);
    // The verdict for this NIR frame on the skin of scan `skinScanId` (0 = no skin yet):
    // true while the hand is where that scan saw it.
    bool judge(uint32_t skinScanId, const cv::Mat& left);

private:
    tracking::GlobalMotionEstimator lastNir_;   // the newest NIR frame
    tracking::GlobalMotionEstimator pending_;   // the frame before the scan being acquired
    tracking::GlobalMotionEstimator reference_; // the frame the current skin is judged by
    bool haveLastNir_ = false;
    uint32_t pendingScanId_ = 0; // the scan pending_ belongs to (0 = none)
    uint32_t skinScanId_ = 0;    // the skin reference_ belongs to
    bool matches_ = false;
};

} // namespace vl::service
