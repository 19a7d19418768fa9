// ray_table.cpp
#include "pipeline/structured_light/ray_table.h"

#include <algorithm>
#include <vector>

namespace vl::structured_light {

RayTable::RayTable(const geometry::CameraModel& camera, int step)
    : imageSize_(camera.size)
    , step_(std::max(1, step))
    , inverseStep_(1.0f / static_cast<float>(step_)) {
    // Samples up to (and one past) the last pixel, so that interpolation never runs out.
    const int w = std::max(2, (camera.size.width - 1 + step_ - 1) / step_ + 1);
    const int h = std::max(2, (camera.size.height - 1 + step_ - 1) / step_ + 1);
    std::vector<cv::Point2f> pixels;
    pixels.reserve(static_cast<size_t>(w) * static_cast<size_t>(h));
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            pixels.emplace_back(static_cast<float>(i * step_), static_cast<float>(j * step_));
    std::vector<cv::Point2f> normalized;
    camera.undistort(pixels, normalized);
    table_.create(h, w, CV_32FC2);
    std::copy(normalized.begin(), normalized.end(), table_.ptr<cv::Point2f>(0));
    maxX_ = static_cast<float>(camera.size.width) - 0.5f;
    maxY_ = static_cast<float>(camera.size.height) - 0.5f;
}

} // namespace vl::structured_light
