// skin_state_builder.h - what the worker needs of one skin scan, made from its skin model: the
// projector warp through the skin, the plane warp at its median depth, and each view's shading.
//
// One builder for the daemon (Runtime::decodeScan, on the scan processor's thread) and for the
// tools and tests that replay what the daemon does (tests/stereo/sequence_replay.*), so that
// what they measure is what the device draws.
//
// With two threads the views' shading maps are made on a helper thread while this one builds
// the warps (they share nothing but the read-only model and rig), which brings each skin to
// the worker sooner (the figures: docs/structured_light.md).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "daemon/config/config.h"
#include "daemon/service/skin_state.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/structured_light/skin_model.h"
#include "pipeline/structured_light/skin_shading.h"

namespace vl::service {

struct SkinStateSettings {
    double workingDistanceMm = 350.0; // pipeline.working_distance_mm
    // pipeline.overlay_2d_vein_depth_mm: the skin warp draws the veins this far under the skin.
    double overlayVeinDepthMm = 2.0;
    bool shading = true; // segmentation.skin_shading: make the views' shading maps
    // The maps' LED ring: segmentation.led_ring_offset_{x,y,z}_mm.
    structured_light::SkinShadingParams shadingParams;
    int threads = 1; // 2: the shading maps beside the warps

    static SkinStateSettings fromConfig(const config::Config& config);
};

// What one build did, for the scan's log line.
struct SkinStateReport {
    double skinShare = 0.0;     // of the projector frame that the skin warp covers
    double warpMs = 0.0;        // the skin and plane warps
    double shadingMs = 0.0;     // both views' shading maps
    bool shadingBeside = false; // the maps were made on a helper thread beside the warps
    // Why a part is missing, "; "-separated (empty: everything was built).
    std::string problems;
};

// Never fails: a part that cannot be built stays empty (SkinState says what each is for) and
// is named in report.problems; the model itself is always kept.
[[nodiscard]] std::shared_ptr<SkinState>
buildSkinState(const geometry::Rig& rig, std::shared_ptr<const structured_light::SkinModel> model,
               uint32_t scanId, const SkinStateSettings& settings,
               SkinStateReport* report = nullptr);

} // namespace vl::service
