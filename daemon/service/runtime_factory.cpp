// runtime_factory.cpp - Runtime::create: backends from the config, and the worker's pipeline.
// (Apart from runtime.cpp so that tests can build a Runtime on fake devices without linking
// every backend.)
#include <spdlog/spdlog.h>

#include "daemon/service/overlay_pipeline_factory.h"
#include "daemon/service/runtime.h"

namespace vl::service {

Expected<std::unique_ptr<Runtime>> Runtime::create(const config::Config& config,
                                                   hal::Clock& clock) {
    auto backends = createBackends(config, clock);
    if (!backends)
        return backends.error();
    // A NIR exposure must end inside its dark refresh, or the projector's overlay lights the
    // frame the veins are found in (and the overlay would feed back into itself).
    const double periodUs = 1e6 / backends->display->refreshHz();
    if (config.camera.sync == "vblank" &&
        config.camera.nirExposureUs + config.gpio.ledSettleUs >= periodUs)
        return Error::badInput("camera.nir_exposure_us " +
                               std::to_string(config.camera.nirExposureUs) +
                               " + gpio.led_settle_us " + std::to_string(config.gpio.ledSettleUs) +
                               " does not fit in one dark projector refresh (" +
                               std::to_string(static_cast<int>(periodUs)) + " us at " +
                               std::to_string(backends->display->refreshHz()) + " Hz)");
    if (!backends->calibrated)
        spdlog::error("calibration: {}; the projector stays blank until it is fixed",
                      backends->calibrationProblem);

    // The worker's pipeline: the 3D veins with the 2D plane overlay as their fallback, or the
    // 2D overlay alone.
    std::unique_ptr<OverlayPipeline> pipeline;
    if (backends->calibrated) {
        auto made = makeOverlayPipeline(backends->rig, config);
        if (!made)
            return made.error();
        pipeline = std::move(*made);
    }
    return std::make_unique<Runtime>(std::move(*backends), std::move(pipeline), config, clock);
}

} // namespace vl::service
