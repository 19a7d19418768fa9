// scene_intersector.h - where a ray meets a scene at one pose of its object: the first surface
// (skin, table, plane target, chessboard or the wall behind it) along it.
#pragma once

#include <limits>

#include <opencv2/core.hpp>

#include "hal/sim/scene.h"
#include "pipeline/geometry/rig.h"

namespace vl::sim {

enum class Material { None, Skin, Table, Plane, Board, Wall };

struct SceneHit {
    Material material = Material::None;
    double t = std::numeric_limits<double>::infinity(); // distance along the (unit) ray, mm
    cv::Vec3d point;                                    // world
    cv::Vec3d normal;                 // world, unit, facing the side the ray came from
    cv::Vec3d objectPoint, objectDir; // in the object frame at this pose (skin, plane, board)
    cv::Vec2d uv;                     // surface coordinates for the material
};

class SceneIntersector {
public:
    // `pose`: object frame -> world for this frame; the table stays at the scene's rest pose.
    SceneIntersector(const Scene& scene, const geometry::RigidTransform& pose);

    // `hint`: the t of a neighbouring ray on the same surface, or < 0; updated.
    [[nodiscard]] SceneHit cast(const cv::Vec3d& origin, const cv::Vec3d& dir, double& hint) const;
    [[nodiscard]] SceneHit cast(const cv::Vec3d& origin, const cv::Vec3d& dir) const {
        double hint = -1;
        return cast(origin, dir, hint);
    }
    // Board-frame (x, y) where a ray meets the board's plane.
    [[nodiscard]] bool boardPoint(const cv::Vec3d& origin, const cv::Vec3d& dir,
                                  cv::Vec2d& xy) const;

private:
    const Scene& scene_;
    geometry::RigidTransform pose_, poseInv_, restInv_;
    cv::Vec3d forward_;
    double wallD_;
};

} // namespace vl::sim
