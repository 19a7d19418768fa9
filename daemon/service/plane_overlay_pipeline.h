// plane_overlay_pipeline.h - the 2D overlay: veins segmented in the left view (IAS method,
// pipeline/segmentation), each drawn as a band along its centreline (render/centerline_band.h;
// or the segmentation mask), into the projector frame through a warp from the left view:
//  - through the scanned skin, while the hand is where it was scanned (exact on the skin);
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
    PlaneOverlayPipeline(const segmentation::SegmentationParams& params, render::PlaneWarp warp,
                         const render::CenterlineBandParams& band = {});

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
    // The warp to draw through, or null when none may be used.
    [[nodiscard]] const render::PlaneWarp* warpFor(const OverlayContext& context) const;
    static OverlayResult withheld(cv::Mat& projectorFrame);

    segmentation::Segmenter segmenter_;
    segmentation::SegmentationResult result_;
    render::PlaneWarp warp_;
    render::CenterlineBandParams band_;
    cv::Mat1b bandImage_; // the left view's band, reused frame to frame
    render::WarpScratch scratch_;
};

} // namespace vl::service
