// plane_warp.cpp
#include "pipeline/render/plane_warp.h"

#include <opencv2/imgproc.hpp>

namespace vl::render {

Expected<PlaneWarp> buildPlaneWarp(const geometry::Rig& rig, double d, double sourceScale) {
    if (!rig.hasProjector())
        return Error::badInput("the calibration has no projector nodes (proj_K, proj_R, ...)");
    const geometry::CameraModel& proj = *rig.projector;
    const geometry::RigidTransform projToLeft = rig.leftToProjector->inverse();
    const cv::Vec3d centre = projToLeft.t; // projector centre in the left frame
    const cv::Size size = proj.size;

    std::vector<cv::Point2f> pixels;
    pixels.reserve(static_cast<size_t>(size.area()));
    for (int v = 0; v < size.height; ++v)
        for (int u = 0; u < size.width; ++u)
            pixels.emplace_back(static_cast<float>(u), static_cast<float>(v));
    std::vector<cv::Point2f> rays;
    proj.undistort(pixels, rays);

    cv::Mat map(size, CV_32FC2);
    for (int v = 0; v < size.height; ++v) {
        auto* row = map.ptr<cv::Vec2f>(v);
        for (int u = 0; u < size.width; ++u) {
            const cv::Point2f& n = rays[static_cast<size_t>(v * size.width + u)];
            const cv::Vec3d dir = projToLeft.R * cv::Vec3d(n.x, n.y, 1.0);
            if (std::abs(dir[2]) < 1e-9) {
                row[u] = {-1e6f, -1e6f};
                continue;
            }
            const double s = (d - centre[2]) / dir[2];
            const cv::Vec3d x = centre + s * dir;
            if (s <= 0 || x[2] <= 0) {
                row[u] = {-1e6f, -1e6f};
                continue;
            }
            const cv::Point2d p = rig.left.project(x);
            row[u] = {static_cast<float>(p.x * sourceScale), static_cast<float>(p.y * sourceScale)};
        }
    }
    PlaneWarp warp;
    warp.projectorSize = size;
    warp.sourceScale = sourceScale;
    cv::convertMaps(map, cv::noArray(), warp.map1, warp.map2, CV_16SC2);
    return warp;
}

void drawWarped(const PlaneWarp& warp, const cv::Mat& mask, const cv::Scalar& colour,
                cv::Mat& scratch, cv::Mat& out) {
    scratch.create(warp.projectorSize, CV_8UC1);
    out.create(warp.projectorSize, CV_8UC3);
    cv::remap(mask, scratch, warp.map1, warp.map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    // out = scratch/255 * colour, per channel (no temporaries).
    for (int y = 0; y < out.rows; ++y) {
        const uint8_t* m = scratch.ptr<uint8_t>(y);
        auto* o = out.ptr<cv::Vec3b>(y);
        for (int x = 0; x < out.cols; ++x) {
            const int a = m[x];
            o[x] = {static_cast<uint8_t>(a * static_cast<int>(colour[0]) / 255),
                    static_cast<uint8_t>(a * static_cast<int>(colour[1]) / 255),
                    static_cast<uint8_t>(a * static_cast<int>(colour[2]) / 255)};
        }
    }
}

} // namespace vl::render
