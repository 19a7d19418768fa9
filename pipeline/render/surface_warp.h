// surface_warp.h - the left camera's view mapped to the projector through the scanned skin:
// for each projector pixel, its ray meets the skin model and the skin point is projected into
// the left camera. Where the scan has no skin, the plane at `fallbackDistanceMm` is used.
//
// This keeps a 2D overlay in place on a curved hand (the plane warp is exact only on the
// plane). Rays are cast on a coarse grid of projector pixels and interpolated (the skin is
// smooth at that scale), so building the warp after a scan takes milliseconds.
#pragma once

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/render/plane_warp.h"
#include "pipeline/structured_light/skin_model.h"

namespace vl::render {

struct SurfaceWarpStats {
    double skinShare = 0.0;     // share of grid rays that met the skin
    double medianDepthMm = 0.0; // median left-camera z of the skin points hit
};

// belowSkinMm: each projector ray is continued this far past the skin (the fallback plane)
// before the point is projected into the left camera, so that a vein that deep under the skin
// is drawn over itself: the left camera and the projector look at it from different places,
// and at the skin a vein 2 mm deep is drawn ~2.4 projector px off its footprint
// (docs/stereo.md, "In the daemon").
Expected<PlaneWarp> buildSurfaceWarp(const geometry::Rig& rig,
                                     const structured_light::SkinModel& skin,
                                     double fallbackDistanceMm, int gridStepPx = 8,
                                     SurfaceWarpStats* stats = nullptr, double belowSkinMm = 0.0);

} // namespace vl::render
