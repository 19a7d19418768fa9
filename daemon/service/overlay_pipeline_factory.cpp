// overlay_pipeline_factory.cpp - see overlay_pipeline_factory.h.
#include "daemon/service/overlay_pipeline_factory.h"

#include "daemon/service/plane_overlay_pipeline.h"
#include "daemon/service/stereo_overlay_pipeline.h"
#include "pipeline/render/centerline_band.h"
#include "pipeline/render/plane_warp.h"

namespace vl::service {

Expected<std::unique_ptr<OverlayPipeline>> makeOverlayPipeline(const geometry::Rig& rig,
                                                               const config::Config& config) {
    auto warp = render::buildPlaneWarp(rig, config.pipeline.workingDistanceMm, 1.0);
    if (!warp)
        return warp.error().in("pipeline.calibration");
    render::CenterlineBandParams band;
    band.widthScale = config.pipeline.overlay2dWidthScale;
    auto plane = std::make_unique<PlaneOverlayPipeline>(config.segmentation, std::move(*warp), band,
                                                        config.pipeline.overlay2dFollowMaxShiftPx);
    if (config.pipeline.overlay != "stereo")
        return std::unique_ptr<OverlayPipeline>(std::move(plane));
    const SteadySettings steady{.frames = config.pipeline.overlaySteadyFrames,
                                .maxShiftPx = config.pipeline.overlaySteadyMaxShiftPx};
    auto stereo = StereoOverlayPipeline::create(rig, config.segmentation, config.stereo,
                                                config.pipeline.stereoMinPairs,
                                                config.pipeline.threads, steady, std::move(plane));
    if (!stereo)
        return stereo.error().in("pipeline.overlay");
    return std::unique_ptr<OverlayPipeline>(std::move(*stereo));
}

} // namespace vl::service
