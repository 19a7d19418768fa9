// grid_map.cpp
#include "pipeline/render/grid_map.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace vl::render {

cv::Size gridSize(cv::Size size, int step) {
    return {(size.width + step - 1) / step + 1, (size.height + step - 1) / step + 1};
}

std::vector<cv::Point2f> gridPixels(cv::Size size, int step) {
    const cv::Size grid = gridSize(size, step);
    std::vector<cv::Point2f> pixels;
    pixels.reserve(static_cast<size_t>(grid.area()));
    for (int j = 0; j < grid.height; ++j)
        for (int i = 0; i < grid.width; ++i)
            pixels.emplace_back(static_cast<float>(i * step), static_cast<float>(j * step));
    return pixels;
}

void interpolateGrid(const cv::Mat& coarse, int step, cv::Size size, cv::Mat& map1, cv::Mat& map2) {
    CV_Assert(coarse.type() == CV_32FC2 && coarse.size() == gridSize(size, step));
    map1.create(size, CV_16SC2);
    map2.create(size, CV_16UC1);
    const cv::Size grid = coarse.size();
    const auto valid = [](const cv::Vec2f& n) { return n[0] > kNoSourcePixel / 2; };
    const auto inverse = 1.0f / static_cast<float>(step);
    // cv::convertMaps' fixed point: 1/32 px, the integer part in map1 and the fraction's
    // (y, x) in map2; far outside (no source) saturates to -32768, which remap() reads as
    // outside the source.
    constexpr int kBits = cv::INTER_BITS, kTab = cv::INTER_TAB_SIZE;
    const auto fixed = [](float v) { return cv::saturate_cast<int>(v * static_cast<float>(kTab)); };
    for (int v = 0; v < size.height; ++v) {
        const float gy = static_cast<float>(v) * inverse;
        const int j = std::min(static_cast<int>(gy), grid.height - 2);
        const float fy = gy - static_cast<float>(j);
        auto* out1 = map1.ptr<cv::Vec2s>(v);
        auto* out2 = map2.ptr<uint16_t>(v);
        const auto* r0 = coarse.ptr<cv::Vec2f>(j);
        const auto* r1 = coarse.ptr<cv::Vec2f>(j + 1);
        for (int u = 0; u < size.width; ++u) {
            const float gx = static_cast<float>(u) * inverse;
            const int i = std::min(static_cast<int>(gx), grid.width - 2);
            const float fx = gx - static_cast<float>(i);
            cv::Vec2f p(kNoSourcePixel, kNoSourcePixel);
            if (valid(r0[i]) && valid(r0[i + 1]) && valid(r1[i]) && valid(r1[i + 1]))
                p = (1 - fy) * ((1 - fx) * r0[i] + fx * r0[i + 1]) +
                    fy * ((1 - fx) * r1[i] + fx * r1[i + 1]);
            const int ix = fixed(p[0]), iy = fixed(p[1]);
            out1[u] = {cv::saturate_cast<int16_t>(ix >> kBits),
                       cv::saturate_cast<int16_t>(iy >> kBits)};
            out2[u] = static_cast<uint16_t>((iy & (kTab - 1)) * kTab + (ix & (kTab - 1)));
        }
    }
}

} // namespace vl::render
