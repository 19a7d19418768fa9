// projector_corners.cpp
#include "pipeline/calibration/projector_corners.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

namespace vl::calibration {

using structured_light::DecodedView;

std::vector<ProjectorCorner> findProjectorCorners(const DecodedView& decoded,
                                                  std::span<const cv::Point2f> cameraCorners,
                                                  double minCornerSpacingPx,
                                                  const ProjectorCornerParams& params) {
    std::vector<ProjectorCorner> out(cameraCorners.size());
    if (decoded.empty())
        return out;
    int half = params.halfWindowPx;
    if (half <= 0)
        half = std::clamp(static_cast<int>(std::lround(0.5 * minCornerSpacingPx)),
                          params.minHalfWindowPx, 40);
    const cv::Size size = decoded.size();
    const int window = (2 * half + 1) * (2 * half + 1);
    const auto minSamples =
        std::max<size_t>(8, static_cast<size_t>(std::ceil(params.minDecodedShare * window)));
    std::vector<cv::Point2f> cam, proj, camPrecise, projPrecise;
    for (size_t i = 0; i < cameraCorners.size(); ++i) {
        const cv::Point2f c = cameraCorners[i];
        const int cx = static_cast<int>(std::lround(c.x)), cy = static_cast<int>(std::lround(c.y));
        cam.clear();
        proj.clear();
        camPrecise.clear();
        projPrecise.clear();
        for (int y = std::max(0, cy - half); y <= std::min(size.height - 1, cy + half); ++y) {
            const float* u = decoded.u.ptr<float>(y);
            const float* v = decoded.v.ptr<float>(y);
            const uint8_t* f = decoded.flags.ptr<uint8_t>(y);
            for (int x = std::max(0, cx - half); x <= std::min(size.width - 1, cx + half); ++x) {
                if (!(f[x] & DecodedView::kDecoded) || !std::isfinite(u[x]) || !std::isfinite(v[x]))
                    continue;
                cam.emplace_back(static_cast<float>(x), static_cast<float>(y));
                proj.emplace_back(u[x], v[x]);
                if ((f[x] & DecodedView::kUPrecise) && (f[x] & DecodedView::kVPrecise)) {
                    camPrecise.push_back(cam.back());
                    projPrecise.push_back(proj.back());
                }
            }
        }
        const bool precise = params.preferPrecise && camPrecise.size() >= minSamples;
        const std::vector<cv::Point2f>& src = precise ? camPrecise : cam;
        const std::vector<cv::Point2f>& dst = precise ? projPrecise : proj;
        if (src.size() < minSamples)
            continue;
        cv::Mat H;
        std::vector<uint8_t> inliers;
        try {
            H = cv::findHomography(src, dst, cv::RANSAC, params.ransacThresholdPx, inliers, 2000,
                                   0.999);
        } catch (const cv::Exception&) {
            continue;
        }
        if (H.empty())
            continue;
        const cv::Matx33d h(H);
        double sum2 = 0.0;
        int n = 0;
        for (size_t k = 0; k < src.size(); ++k) {
            if (!inliers[k])
                continue;
            const cv::Vec3d q = h * cv::Vec3d(src[k].x, src[k].y, 1.0);
            sum2 += std::pow(q[0] / q[2] - dst[k].x, 2) + std::pow(q[1] / q[2] - dst[k].y, 2);
            ++n;
        }
        if (static_cast<size_t>(n) < minSamples)
            continue;
        const cv::Vec3d q = h * cv::Vec3d(c.x, c.y, 1.0);
        if (!(std::abs(q[2]) > 1e-12))
            continue;
        out[i].projector =
            cv::Point2f(static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2]));
        out[i].samples = n;
        out[i].residualPx = std::sqrt(sum2 / n);
    }
    return out;
}

} // namespace vl::calibration
