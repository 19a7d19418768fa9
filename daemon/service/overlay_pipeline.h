// overlay_pipeline.h - the worker's processing of one stereo pair into one projector frame.
//
// The worker owns one OverlayPipeline and calls it for every NIR pair it takes. Implementations
// wire pipeline/ stages together; they must not throw (OpenCV exceptions are caught inside
// and returned as errors), and should not allocate per frame in steady state.
#pragma once

#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"

namespace vl::service {

struct SkinState;

// What the worker knows beyond the images.
struct OverlayContext {
    double budgetMs = 25.0;          // what is left of the frame's budget
    int64_t captureNs = 0;           // exposure start of the pair (left camera)
    const SkinState* skin = nullptr; // the newest skin scan, or null
    bool skinMatchesHand = false;    // the hand has not moved since that scan
    // The newest skin scan found the calibration holding (or did not check it). When it does
    // not, only what rests on a scan's own camera-projector correspondences may be drawn.
    bool calibrationHolds = true;
    // The NIR pair from just before that scan began (the hand where its skin was scanned), when
    // the worker kept it (OverlayPipeline::usesScanPair) and the skin is judged by it; else null.
    const cv::Mat* scanLeft = nullptr;
    const cv::Mat* scanRight = nullptr;
    // How far the hand moved in the left view since the frame the skin is judged by (the
    // worker's global shift, full-resolution px; that frame is scanLeft when it is given), when
    // this frame measured it (also once the hand is off its scan); else nullopt.
    std::optional<cv::Point2d> handShiftPx;
};

struct OverlayResult {
    bool veinsFound = false;         // false = nothing worth projecting (the frame is black)
    bool fallback = false;           // drawn by a lower degradation level than the pipeline's best
    bool stereo = false;             // drawn from 3D veins (a full reconstruction, or tracked)
    bool tracked = false;            // ... moved by the tracker from the last full reconstruction
    bool offScan = false;            // ... while the hand is off its skin scan (tracked)
    bool fromScanPair = false;       // ... first drawn from the scan's own pair (a late skin)
    bool steady = false;             // ... held steady by the vote over earlier frames
    bool followed = false;           // 2D, through the scanned skin with the hand off it
    bool withheld = false;           // nothing may be drawn (the frame is black; veinsFound false)
    const char* fallbackReason = ""; // why, when `fallback` or `withheld` (a string literal)
    double elapsedMs = 0.0;
};

class OverlayPipeline {
public:
    virtual ~OverlayPipeline() = default;
    [[nodiscard]] virtual const char* name() const = 0;
    // Whether process() reads OverlayContext::scanLeft/scanRight: the worker copies every NIR
    // pair for them only then.
    [[nodiscard]] virtual bool usesScanPair() const { return false; }
    // Draws the overlay for the pair into `projectorFrame` (CV_8UC3 at projector size,
    // preallocated).
    virtual Expected<OverlayResult> process(const cv::Mat& left, const cv::Mat& right,
                                            const OverlayContext& context,
                                            cv::Mat& projectorFrame) = 0;
};

} // namespace vl::service
