// centerline_band.cpp - see centerline_band.h.
#include "pipeline/render/centerline_band.h"

#include <algorithm>
#include <cmath>

namespace vl::render {
namespace {

// The pixel index of coordinate v, clamped to [lo, hi] before the cast (a far-off point must
// not overflow it).
int clampedIndex(float v, int lo, int hi) {
    return static_cast<int>(std::clamp(v, static_cast<float>(lo), static_cast<float>(hi)));
}

// Sets the pixels whose centres lie within the capsule of radius r around segment a-b.
void fillCapsule(cv::Mat1b& band, cv::Point2f a, cv::Point2f b, float r) {
    if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y) ||
        !std::isfinite(r))
        return;
    // Empty (x1 < x0) when the capsule lies wholly outside the image.
    const int x0 = clampedIndex(std::floor(std::min(a.x, b.x) - r), 0, band.cols);
    const int y0 = clampedIndex(std::floor(std::min(a.y, b.y) - r), 0, band.rows);
    const int x1 = clampedIndex(std::ceil(std::max(a.x, b.x) + r), -1, band.cols - 1);
    const int y1 = clampedIndex(std::ceil(std::max(a.y, b.y) + r), -1, band.rows - 1);
    const cv::Point2f d = b - a;
    const float len2 = d.dot(d);
    const float r2 = r * r;
    for (int y = y0; y <= y1; ++y) {
        uint8_t* row = band.ptr<uint8_t>(y);
        for (int x = x0; x <= x1; ++x) {
            const cv::Point2f p(static_cast<float>(x) - a.x, static_cast<float>(y) - a.y);
            const float t = len2 > 0.f ? std::clamp(p.dot(d) / len2, 0.f, 1.f) : 0.f;
            const cv::Point2f q = p - t * d;
            if (q.dot(q) <= r2)
                row[x] = 255;
        }
    }
}

} // namespace

void drawCenterlineBand(const segmentation::CenterlineGraph& graph,
                        const CenterlineBandParams& params, cv::Mat1b& band) {
    band.create(graph.imageSize); // a no-op at the same size and type
    band.setTo(0);
    const float scale = static_cast<float>(params.widthScale);
    const float minWidth = static_cast<float>(params.minWidthPx);
    for (const segmentation::CenterlineBranch& branch : graph.branches) {
        if (branch.faint)
            continue;
        const auto points = graph.pointsOf(branch);
        for (size_t i = 0; i + 1 < points.size(); ++i) {
            const float width =
                std::max(minWidth, scale * 0.5f * (points[i].width + points[i + 1].width));
            fillCapsule(band, points[i].position, points[i + 1].position, 0.5f * width);
        }
    }
}

} // namespace vl::render
