// skin_shading.cpp
#include "pipeline/structured_light/skin_shading.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace vl::structured_light {
namespace {

// Fills the NaN samples of `map` with a smooth continuation of the others: a normalised
// convolution (the blurred values over the blurred weights) at widening scales, each sample
// taking the finest scale that reaches it; those no scale reaches take `fallback`. There is
// no edge where the scanned skin ends (the filters would take one for a line), nor inside a
// hole (a projector shadow on the hand).
void fillSmoothly(cv::Mat1f& map, float fallback) {
    cv::Mat1f weight(map.size()), values(map.size());
    for (int y = 0; y < map.rows; ++y)
        for (int x = 0; x < map.cols; ++x) {
            const bool valid = !std::isnan(map(y, x));
            weight(y, x) = valid ? 1.f : 0.f;
            values(y, x) = valid ? map(y, x) : 0.f;
        }
    cv::Mat1b open = weight == 0.f;
    cv::Mat1f num, den;
    for (const double sigma : {2.0, 6.0, 18.0, 54.0}) {
        if (cv::countNonZero(open) == 0)
            return;
        cv::GaussianBlur(values, num, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
        cv::GaussianBlur(weight, den, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
        for (int y = 0; y < map.rows; ++y)
            for (int x = 0; x < map.cols; ++x)
                if (open(y, x) && den(y, x) > 1e-3f) {
                    map(y, x) = num(y, x) / den(y, x);
                    open(y, x) = 0;
                }
    }
    map.setTo(fallback, open);
}

} // namespace

Expected<cv::Mat1f> skinShading(const SkinModel& skin, const geometry::Rig& rig, int view,
                                const SkinShadingParams& params) {
    if (skin.empty())
        return Error::badInput("skin shading: the skin model is empty");
    if (view != 0 && view != 1)
        return Error::badInput("skin shading: view must be 0 (left) or 1 (right)");
    const geometry::CameraModel& camera = view == 0 ? rig.left : rig.right;
    const int step = std::clamp(params.stepPx, 1, 64);
    const cv::Vec3d light =
        params.lightMm.value_or(0.5 * rig.leftToRight.centre() + params.lightOffsetMm);
    const cv::Size samples((camera.size.width + step - 1) / step + 1,
                           (camera.size.height + step - 1) / step + 1);
    const auto cosine = [&](const SurfacePoint& s) {
        return static_cast<float>(
            std::max(params.minCosine, s.normal.dot(cv::normalize(light - s.point))));
    };
    cv::Mat1f map(samples, std::numeric_limits<float>::quiet_NaN());
    if (view == 0) {
        // The skin model is a grid over the left image: read it at each sample.
        for (int j = 0; j < samples.height; ++j)
            for (int i = 0; i < samples.width; ++i) {
                const cv::Point2d pixel(std::min<double>(i * step, camera.size.width - 1),
                                        std::min<double>(j * step, camera.size.height - 1));
                if (const std::optional<SurfacePoint> s = skin.atPixel(pixel))
                    map(j, i) = cosine(*s);
            }
    } else {
        // The right view sees the skin the left grid holds: each left sample's point is
        // projected into it and splatted bilinearly onto its samples, the nearest surface
        // kept where two meet (a knuckle in front of the skin behind it). A projection per
        // point instead of a ray through the model per sample: several times faster.
        struct Splat {
            cv::Point2d at; // right image, sample units
            double depth;
            float value;
        };
        std::vector<Splat> splats;
        splats.reserve(static_cast<size_t>(samples.area()));
        cv::Mat1f nearest(samples, std::numeric_limits<float>::infinity());
        const int leftStep = std::max(1, step / 2); // denser than the right samples: no gaps
        for (int y = 0; y < rig.left.size.height; y += leftStep)
            for (int x = 0; x < rig.left.size.width; x += leftStep) {
                const std::optional<SurfacePoint> s = skin.atPixel({double(x), double(y)});
                if (!s)
                    continue;
                const cv::Vec3d p = rig.leftToRight.apply(s->point);
                if (p[2] <= 0)
                    continue;
                const cv::Point2d q = camera.project(p) / static_cast<double>(step);
                if (q.x < -1 || q.y < -1 || q.x > samples.width || q.y > samples.height)
                    continue;
                splats.push_back({q, p[2], cosine(*s)});
                const int i = cvRound(q.x), j = cvRound(q.y);
                if (i >= 0 && j >= 0 && i < samples.width && j < samples.height)
                    nearest(j, i) = std::min(nearest(j, i), static_cast<float>(p[2]));
            }
        cv::Mat1f sum(samples, 0.f), weight(samples, 0.f);
        constexpr float kSameSurfaceMm = 3.f;
        for (const Splat& sp : splats) {
            const int i0 = static_cast<int>(std::floor(sp.at.x));
            const int j0 = static_cast<int>(std::floor(sp.at.y));
            const double fx = sp.at.x - i0, fy = sp.at.y - j0;
            for (int dj = 0; dj <= 1; ++dj)
                for (int di = 0; di <= 1; ++di) {
                    const int i = i0 + di, j = j0 + dj;
                    if (i < 0 || j < 0 || i >= samples.width || j >= samples.height ||
                        sp.depth > nearest(j, i) + kSameSurfaceMm)
                        continue;
                    const float w = static_cast<float>((di ? fx : 1 - fx) * (dj ? fy : 1 - fy));
                    sum(j, i) += w * sp.value;
                    weight(j, i) += w;
                }
        }
        for (int j = 0; j < samples.height; ++j)
            for (int i = 0; i < samples.width; ++i)
                if (weight(j, i) > 0.05f)
                    map(j, i) = sum(j, i) / weight(j, i);
    }
    std::vector<float> seen;
    seen.reserve(static_cast<size_t>(samples.area()));
    for (int j = 0; j < samples.height; ++j)
        for (int i = 0; i < samples.width; ++i)
            if (!std::isnan(map(j, i)))
                seen.push_back(map(j, i));
    if (seen.empty())
        return Error::badInput(std::string("skin shading: the skin model sees nothing of the ") +
                               (view == 0 ? "left" : "right") + " view");
    std::nth_element(seen.begin(), seen.begin() + static_cast<std::ptrdiff_t>(seen.size() / 2),
                     seen.end());
    const float median = seen[seen.size() / 2];
    fillSmoothly(map, median);
    map /= median;
    // Sample (i, j) is pixel (i * step, j * step): each pixel reads the map at its own
    // coordinates over step, bilinearly.
    const double inv = 1.0 / step;
    const cv::Matx23d pixelToSample(inv, 0, 0, 0, inv, 0);
    cv::Mat1f out;
    cv::warpAffine(map, out, pixelToSample, camera.size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REPLICATE);
    return out;
}

} // namespace vl::structured_light
