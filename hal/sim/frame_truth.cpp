// frame_truth.cpp
#include "hal/sim/frame_truth.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "hal/sim/scene_intersector.h"

namespace vl::sim {

using geometry::RigidTransform;

std::vector<TrueVein> trueVeins(const Scene& scene, const RigidTransform& pose) {
    std::vector<TrueVein> out;
    for (const Vein& v : scene.veins.veins()) {
        TrueVein t;
        t.id = v.id;
        t.parent = v.parent;
        t.parentIndex = v.parentIndex;
        for (const VeinSample& s : v.samples) {
            t.points.push_back(pose.apply(s.point));
            t.radiusMm.push_back(s.radius);
            t.depthMm.push_back(s.depth);
            t.contrast.push_back(s.contrast);
        }
        out.push_back(std::move(t));
    }
    return out;
}

ViewCentrelines trueCentrelines(const Scene& scene, const RigidTransform& pose, io::View view,
                                const std::vector<TrueVein>& veins) {
    const bool left = view == io::View::Left;
    const geometry::CameraModel& cam = left ? scene.rig().left : scene.rig().right;
    const RigidTransform worldToCam = left ? RigidTransform{} : scene.rig().leftToRight;
    const cv::Vec3d centre = worldToCam.centre();
    const SceneIntersector world(scene, pose);
    const double floor = scene.veins.optics().visibilityFloor;
    ViewCentrelines out;
    for (const TrueVein& v : veins) {
        Centreline2d c(v.points.size());
        for (size_t i = 0; i < v.points.size(); ++i) {
            if (v.contrast[i] < floor)
                continue;
            const cv::Vec3d q = worldToCam.apply(v.points[i]);
            if (q[2] <= 1)
                continue;
            const cv::Point2d px = cam.project(q);
            if (!cam.contains(px))
                continue;
            const cv::Vec3d toPoint = v.points[i] - centre;
            const double dist = cv::norm(toPoint);
            const SceneHit hit = world.cast(centre, toPoint / dist);
            if (hit.material != Material::Skin || dist < hit.t ||
                dist - hit.t > VeinTree::kTraceLengthMm)
                continue;
            c[i] = px;
        }
        out.push_back(std::move(c));
    }
    return out;
}

cv::Mat centrelineImage(cv::Size size, const ViewCentrelines& centrelines) {
    cv::Mat img(size, CV_8UC1, cv::Scalar(0));
    constexpr int kShift = 4; // sub-pixel end points
    auto fixed = [](cv::Point2d p) {
        return cv::Point(static_cast<int>(std::lround(p.x * (1 << kShift))),
                         static_cast<int>(std::lround(p.y * (1 << kShift))));
    };
    for (const Centreline2d& c : centrelines)
        for (size_t i = 0; i + 1 < c.size(); ++i) {
            if (c[i] && c[i + 1])
                cv::line(img, fixed(*c[i]), fixed(*c[i + 1]), cv::Scalar(255), 1, cv::LINE_8,
                         kShift);
            else if (c[i] && (i == 0 || !c[i - 1]))
                img.at<uint8_t>(static_cast<int>(std::lround(c[i]->y)),
                                static_cast<int>(std::lround(c[i]->x))) = 255;
        }
    return img;
}

void surfacePoints(const Scene& scene, const RigidTransform& pose, double spacing,
                   std::vector<cv::Vec3f>& points, std::vector<cv::Vec3f>& normals) {
    points.clear();
    normals.clear();
    if (scene.surface.empty())
        return;
    cv::Rect2d box = scene.surface.bounds();
    if (scene.kind == SceneKind::Plane)
        box = {-150, -150, 300, 300};
    const geometry::CameraModel& cam = scene.rig().left;
    for (double v = box.y; v <= box.y + box.height; v += spacing)
        for (double u = box.x; u <= box.x + box.width; u += spacing) {
            if (scene.kind == SceneKind::Hand && scene.hand.baseHeight(u, v) < 0.5)
                continue;
            const SurfaceSample s = scene.surface.sample(u, v);
            const cv::Vec3d p = pose.apply({u, v, -s.h});
            if (p[2] <= 1 || !cam.contains(cam.project(p)))
                continue;
            const cv::Vec3d n = pose.R * HeightField::normalOf(s);
            points.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]),
                                static_cast<float>(p[2]));
            normals.emplace_back(static_cast<float>(n[0]), static_cast<float>(n[1]),
                                 static_cast<float>(n[2]));
        }
}

} // namespace vl::sim
