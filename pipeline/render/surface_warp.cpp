// surface_warp.cpp
#include "pipeline/render/surface_warp.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace vl::render {

Expected<PlaneWarp> buildSurfaceWarp(const geometry::Rig& rig,
                                     const structured_light::SkinModel& skin,
                                     double fallbackDistanceMm, int step, SurfaceWarpStats* stats) {
    if (!rig.hasProjector())
        return Error::badInput("the calibration has no projector nodes (proj_K, proj_R, ...)");
    if (skin.empty())
        return Error::badInput("the skin model is empty");
    const geometry::CameraModel& proj = *rig.projector;
    const geometry::RigidTransform projToLeft = rig.leftToProjector->inverse();
    const cv::Vec3d centre = projToLeft.t;
    const cv::Size size = proj.size;
    const cv::Size grid((size.width + step - 1) / step + 1, (size.height + step - 1) / step + 1);

    std::vector<cv::Point2f> pixels;
    pixels.reserve(static_cast<size_t>(grid.area()));
    for (int j = 0; j < grid.height; ++j)
        for (int i = 0; i < grid.width; ++i)
            pixels.emplace_back(static_cast<float>(i * step), static_cast<float>(j * step));
    std::vector<cv::Point2f> rays;
    proj.undistort(pixels, rays);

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
            const cv::Point2d p = rig.left.project(x);
            row[i] = {static_cast<float>(p.x), static_cast<float>(p.y)};
        }
    }
    // Interpolate the grid to every projector pixel (grid node k sits on pixel k * step).
    cv::Mat full(size, CV_32FC2);
    for (int v = 0; v < size.height; ++v) {
        const float gy = static_cast<float>(v) / static_cast<float>(step);
        const int j = std::min(static_cast<int>(gy), grid.height - 2);
        const float fy = gy - static_cast<float>(j);
        auto* out = full.ptr<cv::Vec2f>(v);
        const auto* r0 = coarse.ptr<cv::Vec2f>(j);
        const auto* r1 = coarse.ptr<cv::Vec2f>(j + 1);
        for (int u = 0; u < size.width; ++u) {
            const float gx = static_cast<float>(u) / static_cast<float>(step);
            const int i = std::min(static_cast<int>(gx), grid.width - 2);
            const float fx = gx - static_cast<float>(i);
            out[u] = (1 - fy) * ((1 - fx) * r0[i] + fx * r0[i + 1]) +
                     fy * ((1 - fx) * r1[i] + fx * r1[i + 1]);
        }
    }
    PlaneWarp warp;
    warp.projectorSize = size;
    warp.sourceScale = 1.0;
    cv::convertMaps(full, cv::noArray(), warp.map1, warp.map2, CV_16SC2);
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
