// plane_overlay_pipeline.h - the 2D overlay: veins found in the left view, drawn into the
// projector frame through the plane homography at the working distance. The worker's first
// pipeline, and the fallback when stereo fails.
#pragma once

#include "daemon/service/overlay_pipeline.h"
#include "daemon/service/ridge_stand_in.h"
#include "pipeline/render/plane_warp.h"

namespace vl::service {

class PlaneOverlayPipeline final : public OverlayPipeline {
public:
    // `warp` must read a half-resolution left image (sourceScale 0.5).
    PlaneOverlayPipeline(cv::Size frameSize, render::PlaneWarp warp);

    [[nodiscard]] const char* name() const override { return "2d-plane (ridge stand-in)"; }
    Expected<OverlayResult> process(const cv::Mat& left, const cv::Mat& right, double budgetMs,
                                    cv::Mat& projectorFrame) override;

private:
    RidgeStandIn detector_;
    render::PlaneWarp warp_;
    cv::Mat scratch_;
};

} // namespace vl::service
