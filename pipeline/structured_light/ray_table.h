// ray_table.h - the undistorted rays of a camera or of the projector, computed once per
// calibration, so that a scan's millions of pixels need no iterative undistortion.
//
// A table for direct lookups holds every pixel; one that is only interpolated may hold every
// `step`-th pixel: lens distortion is smooth enough that bilinear interpolation over two pixels
// stays within 1e-4 pixel, and a quarter of the table stays in cache while a scan's pixels
// look it up in a scattered order.
#pragma once

#include <algorithm>

#include <opencv2/core.hpp>

#include "pipeline/geometry/camera_model.h"

namespace vl::structured_light {

class RayTable {
public:
    RayTable() = default;
    explicit RayTable(const geometry::CameraModel& camera, int step = 1);

    [[nodiscard]] bool empty() const { return table_.empty(); }
    [[nodiscard]] cv::Size imageSize() const { return imageSize_; }
    [[nodiscard]] int step() const { return step_; }

    // Normalised undistorted coordinates (x/z, y/z) of pixel (x, y) (step 1 tables only).
    [[nodiscard]] cv::Point2f at(int x, int y) const { return table_.at<cv::Point2f>(y, x); }
    [[nodiscard]] const cv::Point2f* row(int y) const { return table_.ptr<cv::Point2f>(y); }
    // The same at a sub-pixel position, bilinear between the table's samples (extrapolated
    // beyond the outer ones); false outside the image. Inline: it runs per pixel.
    [[gnu::always_inline]] bool interpolate(float x, float y, cv::Point2f& out) const {
        if (!(x >= -0.5f && y >= -0.5f && x <= maxX_ && y <= maxY_))
            return false;
        const float gx = x * inverseStep_, gy = y * inverseStep_;
        const int w = table_.cols, h = table_.rows;
        const int x0 = std::clamp(static_cast<int>(gx), 0, w - 2); // gx > -0.5: truncation ok
        const int y0 = std::clamp(static_cast<int>(gy), 0, h - 2);
        const float fx = gx - static_cast<float>(x0), fy = gy - static_cast<float>(y0);
        const auto* r0 = table_.ptr<cv::Point2f>(y0) + x0;
        const auto* r1 = r0 + w; // the table is continuous
        const float tx = r0[0].x + (r0[1].x - r0[0].x) * fx;
        const float ty = r0[0].y + (r0[1].y - r0[0].y) * fx;
        const float bx = r1[0].x + (r1[1].x - r1[0].x) * fx;
        const float by = r1[0].y + (r1[1].y - r1[0].y) * fx;
        out.x = tx + (bx - tx) * fy;
        out.y = ty + (by - ty) * fy;
        return true;
    }

private:
    cv::Mat table_; // CV_32FC2, sample (i, j) at pixel (i * step, j * step)
    cv::Size imageSize_;
    int step_ = 1;
    float inverseStep_ = 1.0f;
    float maxX_ = -1.0f, maxY_ = -1.0f; // the image's far edges
};

} // namespace vl::structured_light
