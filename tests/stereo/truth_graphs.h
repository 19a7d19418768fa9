// truth_graphs.h - centreline graphs made from a simulated scene's ground truth instead of the
// segmentation: the "oracle" input that measures the stereo stages alone, and the fast fixtures
// of the unit tests (a scene's true veins projected into both views, no rendering).
#pragma once

#include <cstdint>
#include <vector>

#include "hal/sim/truth_files.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/segmentation/centerline_graph.h"

namespace vl::stereo_test {

struct OracleNoise {
    double positionPx = 0.0; // Gaussian, across the vein (smoothed along it)
    double widthFraction = 0.0;
    uint64_t seed = 1;
};

// One branch per visible stretch of each true vein (at least minPoints visible points), resampled
// every spacingPx, with tangents and the projected vein diameter as width. `skipVeins` lists true
// vein ids left out (veins "seen in this view only" by the other graph).
segmentation::CenterlineGraph
graphFromTruth(const std::vector<sim::TrueVein>& veins, const sim::ViewCentrelines& view,
               const geometry::CameraModel& camera, const geometry::RigidTransform& worldToCamera,
               const OracleNoise& noise = {}, const std::vector<int>& skipVeins = {},
               double spacingPx = 2.0, int minPoints = 6);

} // namespace vl::stereo_test
