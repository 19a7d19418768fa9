// ray_table.cpp
#include "pipeline/structured_light/ray_table.h"

#include <algorithm>
#include <vector>

namespace vl::structured_light {

RayTable::RayTable(const geometry::CameraModel& camera) {
    const cv::Size size = camera.size;
    std::vector<cv::Point2f> pixels;
    pixels.reserve(static_cast<size_t>(size.area()));
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x)
            pixels.emplace_back(static_cast<float>(x), static_cast<float>(y));
    std::vector<cv::Point2f> normalized;
    camera.undistort(pixels, normalized);
    table_.create(size, CV_32FC2);
    std::copy(normalized.begin(), normalized.end(), table_.ptr<cv::Point2f>(0));
}

} // namespace vl::structured_light
