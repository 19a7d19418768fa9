// line_sharpness.cpp - see line_sharpness.h.
#include "pipeline/segmentation/line_sharpness.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace vl::segmentation {
namespace {

constexpr int kMaxReach = 32;

template <typename T>
float pixel(const cv::Mat& img, int x, int y) {
    return static_cast<float>(img.ptr<T>(y)[x]);
}

// Bilinear sample; false outside the image.
template <typename T>
bool sampleAt(const cv::Mat& img, float x, float y, float& v) {
    if (!(x >= 0.f && y >= 0.f && x <= static_cast<float>(img.cols - 1) &&
          y <= static_cast<float>(img.rows - 1)))
        return false;
    const int x0 = std::min(static_cast<int>(x), img.cols - 2);
    const int y0 = std::min(static_cast<int>(y), img.rows - 2);
    const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
    const float a = pixel<T>(img, x0, y0), b = pixel<T>(img, x0 + 1, y0);
    const float c = pixel<T>(img, x0, y0 + 1), d = pixel<T>(img, x0 + 1, y0 + 1);
    v = (a + fx * (b - a)) + fy * ((c + fx * (d - c)) - (a + fx * (b - a)));
    return true;
}

template <typename T>
bool readProfile(const cv::Mat& img, cv::Point2f c, cv::Point2f n, const LineProfileSettings& s,
                 int reach, std::array<float, 2 * kMaxReach + 1>& prof) {
    const cv::Point2f t(n.y, -n.x); // along the line
    const float sign = s.dark ? 1.f : -1.f;
    for (int i = -reach; i <= reach; ++i) {
        float sum = 0.f;
        for (int j = -s.alongHalf; j <= s.alongHalf; ++j) {
            const cv::Point2f q = c + static_cast<float>(i) * n + static_cast<float>(j) * t;
            float v;
            if (!sampleAt<T>(img, q.x, q.y, v))
                return false;
            sum += v;
        }
        prof[static_cast<size_t>(i + reach)] = sign * sum; // dark line = a minimum
    }
    return true;
}

} // namespace

float lineHalfWidth(const cv::Mat& image, cv::Point2f centre, cv::Point2f normal,
                    const LineProfileSettings& s) {
    const int reach = std::clamp(s.reach, 2, kMaxReach);
    const int slack = std::clamp(s.centreSlack, 0, reach - 1);
    std::array<float, 2 * kMaxReach + 1> prof{};
    bool ok = false;
    switch (image.depth()) {
    case CV_8U:
        ok = readProfile<uint8_t>(image, centre, normal, s, reach, prof);
        break;
    case CV_16U:
        ok = readProfile<uint16_t>(image, centre, normal, s, reach, prof);
        break;
    case CV_32F:
        ok = readProfile<float>(image, centre, normal, s, reach, prof);
        break;
    default:
        break;
    }
    if (!ok)
        return -1.f;
    const auto at = [&](int i) { return prof[static_cast<size_t>(i + reach)]; };
    int m = 0;
    for (int i = -slack; i <= slack; ++i)
        if (at(i) < at(m))
            m = i;
    // The surroundings: the brighter of the two ends. A dark band on one side (another vein,
    // the hand's rim) then makes the line look wider, never sharper: a vein is not lost to it.
    const float level =
        std::max(0.5f * (at(-reach) + at(-reach + 1)), 0.5f * (at(reach) + at(reach - 1)));
    const float depth = level - at(m);
    if (!(depth > 0.f))
        return -1.f;
    const float half = at(m) + 0.5f * depth;
    const auto recovery = [&](int step) {
        for (int i = m + step; i >= -reach && i <= reach; i += step)
            if (at(i) >= half) { // crossed between i - step and i: interpolate
                const float a = at(i - step), b = at(i);
                const float frac = b > a ? (half - a) / (b - a) : 1.f;
                return static_cast<float>(std::abs(i - m)) - 1.f + frac;
            }
        return static_cast<float>(reach);
    };
    return 0.5f * (recovery(-1) + recovery(+1));
}

} // namespace vl::segmentation
