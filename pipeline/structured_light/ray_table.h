// ray_table.h - the undistorted ray of every pixel of a camera or of the projector, computed
// once per calibration, so that a scan's millions of pixels need no iterative undistortion.
#pragma once

#include <algorithm>

#include <opencv2/core.hpp>

#include "pipeline/geometry/camera_model.h"

namespace vl::structured_light {

class RayTable {
public:
    RayTable() = default;
    explicit RayTable(const geometry::CameraModel& camera);

    [[nodiscard]] bool empty() const { return table_.empty(); }
    [[nodiscard]] cv::Size size() const { return table_.size(); }

    // Normalised undistorted coordinates (x/z, y/z) of pixel (x, y).
    [[nodiscard]] cv::Point2f at(int x, int y) const { return table_.at<cv::Point2f>(y, x); }
    [[nodiscard]] const cv::Point2f* row(int y) const { return table_.ptr<cv::Point2f>(y); }
    // The same at a sub-pixel position, bilinear between the pixel centres (extrapolated in the
    // half pixel beyond the outer centres); false outside the image. Inline: it runs per pixel.
    [[gnu::always_inline]] bool interpolate(float x, float y, cv::Point2f& out) const {
        const int w = table_.cols, h = table_.rows;
        if (w < 2 || h < 2 ||
            !(x >= -0.5f && y >= -0.5f && x <= static_cast<float>(w) - 0.5f &&
              y <= static_cast<float>(h) - 0.5f))
            return false;
        const int x0 = std::clamp(static_cast<int>(x), 0, w - 2); // x >= -0.5: truncation ok
        const int y0 = std::clamp(static_cast<int>(y), 0, h - 2);
        const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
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
    cv::Mat table_; // CV_32FC2
};

} // namespace vl::structured_light
