// stereo_overlay_pipeline.h - the 3D overlay: both views segmented, their centrelines matched
// and triangulated under the scanned skin (pipeline/stereo), the veins drawn into the
// projector frame from 3D with their depth colours (pipeline/render/vein_projection.h);
// between full reconstructions the tracker moves the last one when a full frame does not fit
// the budget (VeinReconstructor::plan).
//
// The 2D plane overlay (plane_overlay_pipeline.h) draws the frame instead - counted as a
// fallback - whenever the 3D veins cannot be trusted:
//  - no skin scan yet, or the hand has moved since it: without the skin the matcher has no
//    depth range, and on simulated hands its veins are then 7-16 mm off (docs/stereo.md).
//    A hand that moves off its scan is followed first: the tracker moves the last full
//    reconstruction with it (against its key frame, from a frame drawn in 3D, for at most
//    TrackParams::maxFramesOffScan frames) and the 2D overlay is drawn once it loses them.
//    A skin that arrives when the hand has already moved (it moved while the scan was
//    decoded, which on a loaded or slow board takes seconds) has its veins reconstructed once
//    from the pair taken just before the scan (OverlayContext::scanLeft) and followed from
//    there;
//  - the reconstruction failed, or it rests on fewer than `minPairs` measured matches (a
//    handful of matches is as likely a crease seen by both cameras as a vein).
// The left view's segmentation is reused by the fallback, so it costs no second run. Both
// views are segmented graph-only (the matcher needs no more; the refinement, which only the
// maps need, is skipped); the left mask is refined and rendered from the same run only when
// the fallback draws it (Segmenter::renderMaps). With `threads` >= 2
// the right view is segmented on a thread of its own (segmentation_thread.h) while this one
// segments the left.
//
// While the hand rests on its scan, the frames drawn from its 3D veins are held steady by a vote
// over the last few (render/steady_overlay.h); the vote starts again whenever the hand has moved
// by more than `SteadySettings::maxShiftPx` since its first frame, the shift is not measured, or
// a frame is drawn otherwise.
#pragma once

#include <memory>
#include <optional>

#include "daemon/service/overlay_pipeline.h"
#include "daemon/service/plane_overlay_pipeline.h"
#include "daemon/service/segmentation_thread.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/render/steady_overlay.h"
#include "pipeline/render/vein_projection.h"
#include "pipeline/segmentation/segmenter.h"
#include "pipeline/stereo/stereo_params.h"
#include "pipeline/stereo/vein_reconstructor.h"

namespace vl::service {

// How the frames of a resting hand are held steady ([pipeline] overlay_steady_*).
struct SteadySettings {
    int frames = 3;          // the vote's frames (1: off)
    double maxShiftPx = 1.0; // the hand's shift since the vote's first frame that ends it
};

class StereoOverlayPipeline final : public OverlayPipeline {
public:
    // Needs both cameras and the projector in `rig` (BadInput otherwise).
    static Expected<std::unique_ptr<StereoOverlayPipeline>>
    create(const geometry::Rig& rig, const segmentation::SegmentationParams& segmentation,
           const stereo::StereoParams& stereo, int minPairs, int threads,
           const SteadySettings& steady, std::unique_ptr<PlaneOverlayPipeline> fallback);

    [[nodiscard]] const char* name() const override { return "stereo"; }
    [[nodiscard]] bool usesScanPair() const override { return true; }
    Expected<OverlayResult> process(const cv::Mat& left, const cv::Mat& right,
                                    const OverlayContext& context,
                                    cv::Mat& projectorFrame) override;

    // Use create(); `projector` and `fallback` are ready.
    StereoOverlayPipeline(const geometry::Rig& rig,
                          const segmentation::SegmentationParams& segmentation,
                          const stereo::StereoParams& stereo, int minPairs, int threads,
                          const SteadySettings& steady, render::VeinProjector projector,
                          std::unique_ptr<PlaneOverlayPipeline> fallback);

private:
    // process() without the steady vote.
    Expected<OverlayResult> draw(const cv::Mat& left, const cv::Mat& right,
                                 const OverlayContext& context, cv::Mat& projectorFrame);
    // The vote over this frame and the ones before it (when `r` was drawn from 3D veins on the
    // scan and the hand has not moved since the vote began), or its reset.
    void holdSteady(OverlayResult& r, const OverlayContext& context, cv::Mat& projectorFrame);
    // The hand has moved off its scan: the last 3D veins moved by the tracker, or nullopt
    // (nothing drawn) when they cannot be followed into this frame.
    std::optional<OverlayResult> followOffScan(const cv::Mat& left, const cv::Mat& right,
                                               cv::Mat& projectorFrame);
    // The skin has arrived with the hand already off it: the veins reconstructed from the
    // scan's own pair and followed into this frame (once per scan), or nullopt.
    std::optional<OverlayResult> followFromScan(const cv::Mat& left, const cv::Mat& right,
                                                const OverlayContext& context,
                                                cv::Mat& projectorFrame);
    // The skin of this scan for the reconstructor and both segmenters (once per scan).
    void adoptSkin(const SkinState& skin);
    // A full reconstruction of the pair into frame_: why it cannot be drawn ("" when it can).
    // `leftSegmented`: segLeft_ holds the pair's left view.
    Expected<const char*> reconstructPair(const cv::Mat& left, const cv::Mat& right,
                                          bool& leftSegmented);
    // The 2D overlay instead; `leftSegmented`: segLeft_ holds this frame's left view.
    Expected<OverlayResult> fallBack(const char* reason, bool leftSegmented, const cv::Mat& left,
                                     const cv::Mat& right, const OverlayContext& context,
                                     cv::Mat& projectorFrame);

    segmentation::Segmenter leftSegmenter_;
    segmentation::SegmentationResult segLeft_;
    SegmentationThread right_; // on a thread of its own when threads >= 2
    stereo::VeinReconstructor reconstructor_;
    stereo::VeinFrame frame_;
    render::VeinProjector projector_;
    std::unique_ptr<PlaneOverlayPipeline> fallback_;
    render::SteadyOverlay steady_;
    double steadyMaxShiftPx_ = 1.0;
    cv::Point2d steadyOrigin_;  // the hand's shift at the vote's first frame
    uint32_t steadyScanId_ = 0; // the scan the vote's frames were drawn on
    int minPairs_ = 0;
    uint32_t skinScanId_ = 0;
    uint32_t scanPairTried_ = 0; // the scan whose own pair was last reconstructed from
    bool haveSkin_ = false;
    bool last3d_ = false; // the last frame was drawn from 3D veins (full or tracked)
};

} // namespace vl::service
