// runtime_factory.cpp - Runtime::create: backends from the config, and the worker's pipeline.
// (Apart from runtime.cpp so that tests can build a Runtime on fake devices without linking
// every backend.)
#include <spdlog/spdlog.h>

#include "daemon/service/plane_overlay_pipeline.h"
#include "daemon/service/runtime.h"
#include "pipeline/render/plane_warp.h"

namespace vl::service {

Expected<std::unique_ptr<Runtime>> Runtime::create(const config::Config& config,
                                                   hal::Clock& clock) {
    auto backends = createBackends(config, clock);
    if (!backends)
        return backends.error();
    if (!backends->calibrated)
        spdlog::error("calibration: {}; the projector stays blank until it is fixed",
                      backends->calibrationProblem);

    // The worker's pipeline: the 2D plane overlay until stereo reconstruction lands.
    std::unique_ptr<OverlayPipeline> pipeline;
    const cv::Size frameSize = backends->left->size();
    if (backends->calibrated) {
        auto warp = render::buildPlaneWarp(backends->rig, config.pipeline.workingDistanceMm, 0.5);
        if (!warp)
            return warp.error().in("pipeline.calibration");
        pipeline = std::make_unique<PlaneOverlayPipeline>(frameSize, std::move(*warp));
    }
    return std::make_unique<Runtime>(std::move(*backends), std::move(pipeline), config, clock);
}

} // namespace vl::service
