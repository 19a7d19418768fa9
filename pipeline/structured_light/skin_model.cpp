// skin_model.cpp
#include "pipeline/structured_light/skin_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/structured_light/skin_model_builder.h"
#include "pipeline/structured_light/skin_reconstructor.h"

namespace vl::structured_light {

SkinModel SkinModel::build(const SkinCloud& cloud, const geometry::CameraModel& left,
                           const SkinModelParams& params) {
    return SkinModelBuilder(left, params).build(cloud);
}

SkinModel SkinModel::build(const std::vector<cv::Point3f>& points,
                           const geometry::CameraModel& left, const SkinModelParams& params) {
    return SkinModelBuilder(left, params).build(points);
}

bool SkinModel::sample(cv::Point2d pixel, cv::Vec3d& point, cv::Vec3d& normal, double& z) const {
    if (z_.empty())
        return false;
    const double gx = (pixel.x - (step_ - 1) / 2.0) / step_;
    const double gy = (pixel.y - (step_ - 1) / 2.0) / step_;
    if (!(gx > -1.0 && gy > -1.0 && gx < z_.cols && gy < z_.rows))
        return false;
    const int i0 = static_cast<int>(std::floor(gx)), j0 = static_cast<int>(std::floor(gy));
    const double fx = gx - i0, fy = gy - j0;
    double wsum = 0;
    cv::Vec3d p(0, 0, 0), n(0, 0, 0);
    double zs = 0;
    for (int dj = 0; dj <= 1; ++dj)
        for (int di = 0; di <= 1; ++di) {
            const int i = i0 + di, j = j0 + dj;
            if (i < 0 || j < 0 || i >= z_.cols || j >= z_.rows)
                continue;
            const double zn = z_.at<double>(j, i);
            if (!(zn == zn))
                continue;
            const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy);
            wsum += w;
            p += w * point_.at<cv::Vec3d>(j, i);
            n += w * normal_.at<cv::Vec3d>(j, i);
            zs += w * zn;
        }
    // Up to half a node beyond the scanned nodes, not further.
    if (wsum < 0.5)
        return false;
    point = p / wsum;
    normal = cv::normalize(n);
    z = zs / wsum;
    return true;
}

std::optional<SurfacePoint> SkinModel::atPixel(cv::Point2d pixel) const {
    SurfacePoint s;
    double z = 0;
    if (!sample(pixel, s.point, s.normal, z))
        return std::nullopt;
    s.distance = cv::norm(s.point);
    return s;
}

std::optional<SurfacePoint> SkinModel::skinAbove(const cv::Vec3d& p) const {
    if (empty() || !(p[2] > 0))
        return std::nullopt;
    cv::Vec3d s, n;
    double z = 0;
    if (!sample(camera_.project(p), s, n, z))
        return std::nullopt;
    // Fixed point: the foot of the perpendicular from p on the tangent plane at s, seen again
    // through the camera, until the surface point stops moving.
    for (int k = 0; k < 8; ++k) {
        const cv::Vec3d foot = p + n * (s - p).dot(n);
        if (!(foot[2] > 0))
            break;
        cv::Vec3d s2, n2;
        if (!sample(camera_.project(foot), s2, n2, z))
            break;
        const double moved = cv::norm(s2 - s);
        s = s2;
        n = n2;
        if (moved < 1e-5)
            break;
    }
    SurfacePoint out{s, n, (s - p).dot(n)};
    if (std::abs(out.distance) > params_.maxQueryDistanceMm)
        return std::nullopt;
    return out;
}

std::optional<SurfacePoint> SkinModel::alongRay(const cv::Vec3d& origin,
                                                const cv::Vec3d& direction) const {
    if (empty())
        return std::nullopt;
    const cv::Vec3d d = cv::normalize(direction);
    if (std::abs(d[2]) < 1e-6)
        return std::nullopt;
    // The stretch of the ray within the model's depth range, marched in half-millimetre steps
    // from the near end: the first step from in front of the surface to behind it brackets the
    // first hit, refined by bisection.
    const double zLo = minZ_ - 5.0, zHi = maxZ_ + 5.0;
    double t0 = (zLo - origin[2]) / d[2], t1 = (zHi - origin[2]) / d[2];
    if (t0 > t1)
        std::swap(t0, t1);
    t0 = std::max(t0, 0.0);
    if (t1 <= t0)
        return std::nullopt;
    // f(t) > 0: the ray point is in front of the surface along the camera ray through it.
    const auto f = [&](double t, double& value) {
        const cv::Vec3d x = origin + t * d;
        cv::Vec3d s, n;
        double z = 0;
        if (!(x[2] > 0) || !sample(camera_.project(x), s, n, z))
            return false;
        value = z - x[2];
        return true;
    };
    constexpr double kStep = 0.5;
    double prevT = 0, prevF = 0;
    bool havePrev = false;
    for (double t = t0; t <= t1 + kStep; t += kStep) {
        double ft = 0;
        if (!f(t, ft)) {
            havePrev = false;
            continue;
        }
        if (havePrev && prevF > 0 && ft <= 0) {
            double a = prevT, b = t;
            for (int k = 0; k < 40 && b - a > 1e-6; ++k) {
                const double mid = 0.5 * (a + b);
                double fm = 0;
                if (!f(mid, fm))
                    break;
                (fm > 0 ? a : b) = mid;
            }
            const double th = 0.5 * (a + b);
            SurfacePoint s;
            double z = 0;
            const cv::Vec3d x = origin + th * d;
            if (!sample(camera_.project(x), s.point, s.normal, z))
                return std::nullopt;
            s.point = x;
            s.distance = th;
            return s;
        }
        prevT = t;
        prevF = ft;
        havePrev = true;
    }
    return std::nullopt;
}

} // namespace vl::structured_light
