// skin_fit.h - whether the hand is still where the newest skin scan saw it (the worker's
// verdict, frame by frame; only then is the scanned skin used, else the 2D overlay is drawn
// and a new scan is asked for).
//
// The reference is the last NIR frame before the scan began: the scan itself is abandoned when
// the hand moves during it (its check frames), so that frame shows the hand where the skin was
// scanned, and motion while the scan is decoded (a second or two) is seen too. A skin whose
// scan had no such frame (the first frame of NIR after an uninterrupted scan sequence, a skin
// from elsewhere) takes the first NIR frame after it arrives. Once the hand has moved by more
// than kSkinMotionPx (or a frame cannot be measured, or a translation does not explain it) the
// skin stays stale until the next scan.
//
// With `keepPairs` it also keeps that frame's stereo pair (both views, copied as they pass): the
// 3D pipeline reconstructs the veins from it, where the skin was scanned, when the hand has moved
// while the scan was decoded, and the tracker follows them from there (stereo_overlay_pipeline.h).
//
// No allocation per frame: the estimators' buffers and the pairs are made once and swapped.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "daemon/service/overlay_pipeline.h"
#include "pipeline/tracking/global_motion.h"

namespace vl::service {

// One NIR stereo pair, 8-bit, at the frame size.
struct NirPair {
    cv::Mat left, right;
};

class SkinFit {
public:
    // Beside this shift, what it leaves unexplained: past tracking::kMaxTranslationResidual the
    // hand turned, lifted or changed shape (or the shift is a wrong one): the skin no longer fits.
    static constexpr double kSkinMotionPx = 3.0;

    explicit SkinFit(cv::Size frameSize, bool keepPairs = false);

    // Every NIR frame the worker analyses, before judge(); `right` is read only with keepPairs.
    void nirFrame(const cv::Mat& left, const cv::Mat& right);
    // The first frame of scan `scanId` arrived: the last NIR frame becomes its reference.
    void scanStarted(uint32_t scanId);
    // The verdict for this NIR frame on the skin of scan `skinScanId` (0 = no skin yet):
    // true while the hand is where that scan saw it.
    bool judge(uint32_t skinScanId, const cv::Mat& left);
    // With keepPairs: the pair the skin of the last judge() is judged by, when that was the frame
    // before its scan (the hand where the skin was scanned); null otherwise (no such frame: the
    // skin is judged from its arrival, when it fits by definition).
    [[nodiscard]] const NirPair* scanPair() const;
    // Hands scanPair() and, when the last judge() measured it (also once the skin is stale), the
    // hand's shift since the frame the skin is judged by to the pipeline
    // (OverlayContext::scanLeft, scanRight, handShiftPx). Handed over also when a translation
    // leaves much unexplained: the 2D overlay drawn through the skin still shows the veins where
    // the left view sees them now, and the tracker's checks judge its guess.
    void handOver(OverlayContext& context) const;

private:
    tracking::GlobalMotionEstimator lastNir_;   // the newest NIR frame
    tracking::GlobalMotionEstimator pending_;   // the frame before the scan being acquired
    tracking::GlobalMotionEstimator reference_; // the frame the current skin is judged by
    // The same frames' pairs (with keepPairs; empty otherwise).
    NirPair lastPair_, pendingPair_, referencePair_;
    bool keepPairs_ = false;
    bool lastPairValid_ = false, pendingPairValid_ = false, haveReferencePair_ = false;
    bool haveLastNir_ = false;
    uint32_t pendingScanId_ = 0; // the scan pending_ belongs to (0 = none)
    uint32_t skinScanId_ = 0;    // the skin reference_ belongs to
    bool matches_ = false;
    tracking::GlobalMotion drift_; // reference -> the last judge()'s frame; invalid if unmeasured
};

} // namespace vl::service
