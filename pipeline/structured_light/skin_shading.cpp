// skin_shading.cpp
#include "pipeline/structured_light/skin_shading.h"

#include <algorithm>
#include <cmath>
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
    const cv::Vec3d light = params.lightMm.value_or(0.5 * rig.leftToRight.centre());
    // Left camera frame: the view's optical centre and its rays.
    const cv::Vec3d origin = view == 0 ? cv::Vec3d(0, 0, 0) : rig.leftToRight.centre();
    const cv::Matx33d toLeft = view == 0 ? cv::Matx33d::eye() : rig.leftToRight.R.t();
    const cv::Size samples((camera.size.width + step - 1) / step + 1,
                           (camera.size.height + step - 1) / step + 1);
    cv::Mat1f map(samples, std::numeric_limits<float>::quiet_NaN());
    std::vector<float> seen;
    seen.reserve(static_cast<size_t>(samples.area()));
    for (int j = 0; j < samples.height; ++j)
        for (int i = 0; i < samples.width; ++i) {
            const cv::Point2d pixel(std::min<double>(i * step, camera.size.width - 1),
                                    std::min<double>(j * step, camera.size.height - 1));
            const std::optional<SurfacePoint> s =
                view == 0 ? skin.atPixel(pixel) : skin.alongRay(origin, toLeft * camera.ray(pixel));
            if (!s)
                continue;
            const cv::Vec3d toLight = cv::normalize(light - s->point);
            const double c = std::max(params.minCosine, s->normal.dot(toLight));
            map(j, i) = static_cast<float>(c);
            seen.push_back(static_cast<float>(c));
        }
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
