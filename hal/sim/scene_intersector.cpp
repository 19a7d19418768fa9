// scene_intersector.cpp
#include "hal/sim/scene_intersector.h"

#include <cmath>

namespace vl::sim {

using geometry::RigidTransform;

SceneIntersector::SceneIntersector(const Scene& scene, const RigidTransform& pose)
    : scene_(scene)
    , pose_(pose)
    , poseInv_(pose.inverse())
    , restInv_(scene.objectToWorld.inverse())
    , forward_(scene.forward())
    , wallD_(scene.forward().dot(scene.layout.centreToWorld.t) + scene.wallDistanceMm) {}

SceneHit SceneIntersector::cast(const cv::Vec3d& o, const cv::Vec3d& d, double& hint) const {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    SceneHit h;
    const cv::Vec3d oo = poseInv_.apply(o);
    const cv::Vec3d dd = poseInv_.R * d;
    switch (scene_.kind) {
    case SceneKind::Hand:
    case SceneKind::Plane: {
        double tTable = kInf;
        cv::Vec3d orr, dr;
        if (scene_.table) {
            orr = restInv_.apply(o);
            dr = restInv_.R * d;
            if (dr[2] > 1e-9)
                tTable = -orr[2] / dr[2];
        }
        double t = 0;
        if (scene_.surface.intersect(oo, dd, 0, std::isfinite(tTable) ? tTable : 1e5, t, hint)) {
            hint = t;
            const cv::Vec3d p = oo + t * dd;
            const SurfaceSample s = scene_.surface.sample(p[0], p[1]);
            h.material = scene_.kind == SceneKind::Hand ? Material::Skin : Material::Plane;
            h.t = t;
            h.objectPoint = p;
            h.objectDir = dd;
            h.uv = {p[0], p[1]};
            h.normal = pose_.R * HeightField::normalOf(s);
        } else if (std::isfinite(tTable)) {
            hint = -1;
            h.material = Material::Table;
            h.t = tTable;
            const cv::Vec3d p = orr + tTable * dr;
            h.uv = {p[0], p[1]};
            h.normal = scene_.objectToWorld.R * cv::Vec3d(0, 0, -1);
        }
        break;
    }
    case SceneKind::Board: {
        if (dd[2] > 1e-9) {
            const double t = -oo[2] / dd[2];
            const cv::Vec3d p = oo + t * dd;
            if (t > 0 && scene_.board.contains(p[0], p[1])) {
                h.material = Material::Board;
                h.t = t;
                h.objectPoint = p;
                h.objectDir = dd;
                h.uv = {p[0], p[1]};
                h.normal = pose_.R * cv::Vec3d(0, 0, -1);
                break;
            }
        }
        const double fd = forward_.dot(d);
        if (fd > 1e-9) {
            h.material = Material::Wall;
            h.t = (wallD_ - forward_.dot(o)) / fd;
            const cv::Vec3d p = o + h.t * d;
            h.uv = {p[0], p[1]};
            h.normal = -forward_;
        }
        break;
    }
    }
    if (h.material != Material::None)
        h.point = o + h.t * d;
    return h;
}

bool SceneIntersector::boardPoint(const cv::Vec3d& o, const cv::Vec3d& d, cv::Vec2d& xy) const {
    const cv::Vec3d oo = poseInv_.apply(o);
    const cv::Vec3d dd = poseInv_.R * d;
    if (dd[2] <= 1e-9)
        return false;
    const double t = -oo[2] / dd[2];
    xy = {oo[0] + t * dd[0], oo[1] + t * dd[1]};
    return true;
}

} // namespace vl::sim
