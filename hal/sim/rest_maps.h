// rest_maps.h - what the live SimRig renders one pose of the hand from: per camera the light
// maps of the hand in that pose (view_maps.h, with the projector's shadows and mapping for that
// pose), and the skin points the motion homography is fitted to when the hand has moved off it.
#pragma once

#include <array>
#include <memory>
#include <stop_token>
#include <vector>

#include <opencv2/core.hpp>

#include "hal/sim/scene.h"
#include "hal/sim/view_maps.h"
#include "pipeline/geometry/rig.h"

namespace vl::sim {

struct RestView {
    ViewMaps maps; // light maps only (the ground-truth maps are released)
    // Skin points this camera sees in the pose (world frame) and their pixels.
    std::vector<cv::Vec3d> anchors;
    std::vector<cv::Point2d> anchorPixels;
};

struct RestMaps {
    long rest = 0;                   // the motion script's rest (0: the scene's own pose)
    geometry::RigidTransform offset; // the hand's displacement in it (MotionScript::offset)
    std::array<RestView, 2> views;   // left, right
};

// The rays of the projector and the two cameras: computed once, used for every pose.
struct RigRays {
    ViewRays projector;
    std::array<ViewRays, 2> cameras;
};
RigRays makeRigRays(const Scene& scene);

struct RestMapsRequest {
    bool parallel = true; // ViewMapsRequest::parallel
    std::stop_token stop; // nullptr is returned once a stop is requested
};

// The maps of the hand displaced by `offset` (hand frame, as MotionScript::offset): about a
// second of one core per camera at 1280x1024.
std::unique_ptr<RestMaps> computeRestMaps(const Scene& scene, const RigRays& rays, long rest,
                                          const geometry::RigidTransform& offset,
                                          const RestMapsRequest& request = {});

} // namespace vl::sim
