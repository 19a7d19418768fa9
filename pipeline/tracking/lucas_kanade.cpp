// lucas_kanade.cpp - see lucas_kanade.h.
#include "pipeline/tracking/lucas_kanade.h"

#include <algorithm>
#include <cmath>

namespace vl::tracking {

namespace {

inline bool inside(const cv::Mat1f& img, float x, float y, int r) {
    return x - r >= 0.f && y - r >= 0.f && x + r < static_cast<float>(img.cols - 1) &&
           y + r < static_cast<float>(img.rows - 1);
}

// The bilinear samples of the side x side window whose first sample is at (x, y), row by row.
// All its samples share one fractional offset, so the weights are found once and each row is a
// plain loop over neighbouring pixels (vectorised); `inside` has checked the bounds.
inline void sampleWindow(const cv::Mat1f& img, float x, float y, int side, float* out) {
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
    for (int v = 0; v < side; ++v) {
        const float* __restrict a = img.ptr<float>(y0 + v) + x0;
        const float* __restrict b = img.ptr<float>(y0 + v + 1) + x0;
        float* __restrict o = out + v * side;
        for (int u = 0; u < side; ++u) {
            const float top = a[u] + fx * (a[u + 1] - a[u]);
            const float bot = b[u] + fx * (b[u + 1] - b[u]);
            o[u] = top + fy * (bot - top);
        }
    }
}

} // namespace

bool LucasKanade::track(const ImagePyramid& prev, const ImagePyramid& next, cv::Point2f from,
                        cv::Point2f guess, cv::Point2f& to, float* residual) const {
    const int r = std::clamp(params_.windowRadius, 1, kMaxRadius);
    const int side = 2 * r + 1;
    float tI[(2 * kMaxRadius + 1) * (2 * kMaxRadius + 1)];
    float tX[(2 * kMaxRadius + 1) * (2 * kMaxRadius + 1)];
    float tY[(2 * kMaxRadius + 1) * (2 * kMaxRadius + 1)];
    float tJ[(2 * kMaxRadius + 1) * (2 * kMaxRadius + 1)];
    const int levels = std::min(prev.levels(), next.levels());
    // Displacement at the current level, in that level's pixels.
    cv::Point2f d =
        ImagePyramid::toLevel(guess, levels - 1) - ImagePyramid::toLevel(from, levels - 1);
    float err = 0;
    for (int l = levels - 1; l >= 0; --l) {
        const cv::Mat1f& I = prev.image(l);
        const cv::Mat1f& J = next.image(l);
        const cv::Point2f p = ImagePyramid::toLevel(from, l);
        if (!inside(I, p.x, p.y, r))
            return false;
        const float rf = static_cast<float>(r);
        sampleWindow(I, p.x - rf, p.y - rf, side, tI);
        sampleWindow(prev.gradX(l), p.x - rf, p.y - rf, side, tX);
        sampleWindow(prev.gradY(l), p.x - rf, p.y - rf, side, tY);
        double gxx = 0, gxy = 0, gyy = 0;
        for (int k = 0; k < side * side; ++k) {
            gxx += tX[k] * tX[k];
            gxy += tX[k] * tY[k];
            gyy += tY[k] * tY[k];
        }
        const double det = gxx * gyy - gxy * gxy;
        const double tr = gxx + gyy;
        const double minEig = 0.5 * (tr - std::sqrt(std::max(0.0, tr * tr - 4 * det)));
        if (minEig / (side * side) < params_.minEigen)
            return false;
        for (int it = 0; it < params_.iterations; ++it) {
            const float qx = p.x + d.x, qy = p.y + d.y;
            if (!inside(J, qx, qy, r))
                return false;
            sampleWindow(J, qx - rf, qy - rf, side, tJ);
            double bx = 0, by = 0, e = 0;
            for (int k = 0; k < side * side; ++k) {
                const float diff = tI[k] - tJ[k];
                bx += diff * tX[k];
                by += diff * tY[k];
                e += std::abs(diff);
            }
            err = static_cast<float>(e / (side * side));
            const double sx = (gyy * bx - gxy * by) / det;
            const double sy = (gxx * by - gxy * bx) / det;
            d.x += static_cast<float>(sx);
            d.y += static_cast<float>(sy);
            if (sx * sx + sy * sy < params_.epsilonPx * params_.epsilonPx)
                break;
        }
        if (l > 0)
            d *= 2.f;
    }
    to = ImagePyramid::fromLevel(ImagePyramid::toLevel(from, 0) + d, 0);
    if (residual)
        *residual = err;
    return std::isfinite(to.x) && std::isfinite(to.y);
}

} // namespace vl::tracking
