// overlay_pipeline_factory.h - the worker's overlay pipeline as the config asks for it: the 3D
// veins with the 2D plane overlay as their fallback (`pipeline.overlay = "stereo"`), or the 2D
// overlay alone ("2d"). Runtime::create builds it for the daemon; the sequence replay of the
// tests builds the same one.
#pragma once

#include <memory>

#include "daemon/config/config.h"
#include "daemon/service/overlay_pipeline.h"
#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"

namespace vl::service {

// `rig` must be calibrated (both cameras and, for "stereo", the projector).
Expected<std::unique_ptr<OverlayPipeline>> makeOverlayPipeline(const geometry::Rig& rig,
                                                               const config::Config& config);

} // namespace vl::service
