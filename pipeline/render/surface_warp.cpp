// surface_warp.cpp
#include "pipeline/render/surface_warp.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "pipeline/render/grid_map.h"

namespace vl::render {

Expected<PlaneWarp> buildSurfaceWarp(const geometry::Rig& rig,
                                     const structured_light::SkinModel& skin,
                                     double fallbackDistanceMm, int step, SurfaceWarpStats* stats,
                                     double belowSkinMm) {
    if (!rig.hasProjector())
        return Error::badInput("the calibration has no projector nodes (proj_K, proj_R, ...)");
    if (skin.empty())
        return Error::badInput("the skin model is empty");
    const geometry::CameraModel& proj = *rig.projector;
    const geometry::RigidTransform projToLeft = rig.leftToProjector->inverse();
    const cv::Vec3d centre = projToLeft.t;
    const cv::Size size = proj.size;
    const cv::Size grid = gridSize(size, step);
    std::vector<cv::Point2f> rays;
    proj.undistort(gridPixels(size, step), rays);

    cv::Mat coarse(grid, CV_32FC2);
    std::vector<double> depths;
    int hits = 0;
    for (int j = 0; j < grid.height; ++j) {
        auto* row = coarse.ptr<cv::Vec2f>(j);
        for (int i = 0; i < grid.width; ++i) {
            const cv::Point2f& n = rays[static_cast<size_t>(j * grid.width + i)];
            const cv::Vec3d dir = cv::normalize(projToLeft.R * cv::Vec3d(n.x, n.y, 1.0));
            cv::Vec3d x;
            if (auto s = skin.alongRay(centre, dir)) {
                x = s->point;
                depths.push_back(x[2]);
                ++hits;
            } else {
                const double t = (fallbackDistanceMm - centre[2]) / dir[2];
                x = centre + t * dir;
            }
            const cv::Point2d p = rig.left.project(x + belowSkinMm * dir);
            row[i] = {static_cast<float>(p.x), static_cast<float>(p.y)};
        }
    }
    PlaneWarp warp;
    warp.projectorSize = size;
    warp.sourceScale = 1.0;
    interpolateGrid(coarse, step, size, warp.map1, warp.map2);
    indexWarpTiles(warp, rig.left.size);
    if (stats) {
        stats->skinShare = static_cast<double>(hits) / grid.area();
        if (!depths.empty()) {
            std::nth_element(depths.begin(), depths.begin() + static_cast<long>(depths.size() / 2),
                             depths.end());
            stats->medianDepthMm = depths[depths.size() / 2];
        }
    }
    return warp;
}

} // namespace vl::render
