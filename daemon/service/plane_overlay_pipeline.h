// plane_overlay_pipeline.h - the 2D overlay: veins segmented in the left view (IAS method,
// pipeline/segmentation), each drawn as a band along its centreline (render/centerline_band.h;
// or the segmentation mask), into the projector frame through a warp from the left view:
//  - through the scanned skin, while the hand is where it was scanned (exact on the skin);
//  - still through the scanned skin once the hand has moved off its scan by at most
//    `followMaxShiftPx` (the worker's global shift in the left view) while the calibration
//    holds: a hand that translates parallel to the image (most of how a hand drifts) moves its
//    veins in the left view and its skin in the projector by the same amount to first order,
//    so the scan's warp keeps the band on the veins, off only by the relief's change under the
//    shift - where the plane misses the whole relief (docs/stereo.md, "In the daemon");
//  - else through the plane at the scanned skin's median depth;
//  - else (no scan yet) through the plane at the configured working distance.
// When the newest scan found the calibration off, only the first: the skin's warp maps each
// projector pixel to the left pixel that decoded it in the scan (both rays and the skin come
// from the same calibration, so its errors cancel), while the planes rest on the calibration
// alone. With the hand off the scanned skin the frame is then black (`withheld`).
// The worker's first pipeline, and the fallback when stereo fails.
#pragma once

#include "daemon/service/overlay_pipeline.h"
#include "pipeline/render/centerline_band.h"
#include "pipeline/render/plane_warp.h"
#include "pipeline/segmentation/segmenter.h"

namespace vl::service {

class PlaneOverlayPipeline final : public OverlayPipeline {
public:
    // `warp` reads the left image at full resolution (sourceScale 1). band.widthScale 0 draws
    // the segmentation mask instead of the band.
    // `followMaxShiftPx` 0: never through the skin once the hand is off its scan.
    PlaneOverlayPipeline(const segmentation::SegmentationParams& params, render::PlaneWarp warp,
                         const render::CenterlineBandParams& band = {},
                         double followMaxShiftPx = 0.0);

    [[nodiscard]] const char* name() const override { return "2d-plane"; }
    Expected<OverlayResult> process(const cv::Mat& left, const cv::Mat& right,
                                    const OverlayContext& context,
                                    cv::Mat& projectorFrame) override;
    // Draws an already segmented left view (the stereo pipeline's fallback); its mask only
    // when drawsMask().
    Expected<OverlayResult> draw(const segmentation::SegmentationResult& left,
                                 const OverlayContext& context, cv::Mat& projectorFrame);
    [[nodiscard]] bool drawsMask() const { return band_.widthScale <= 0.0; }

private:
    // The hand is off its scan by no more than followMaxShiftPx_ and the calibration holds.
    [[nodiscard]] bool skinFollowsHand(const OverlayContext& context) const;
    // The warp to draw through, or null when none may be used.
    [[nodiscard]] const render::PlaneWarp* warpFor(const OverlayContext& context) const;
    static OverlayResult withheld(cv::Mat& projectorFrame);

    segmentation::Segmenter segmenter_;
    segmentation::SegmentationResult result_;
    render::PlaneWarp warp_;
    render::CenterlineBandParams band_;
    double followMaxShiftPx_ = 0.0;
    cv::Mat1b bandImage_; // the left view's band, reused frame to frame
    render::WarpScratch scratch_;
};

} // namespace vl::service
