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

template <typename Visit>
double SkinModel::visitCell(cv::Point2d pixel, Visit&& visit) const {
    if (z_.empty())
        return 0;
    const double gx = (pixel.x - (step_ - 1) / 2.0) / step_;
    const double gy = (pixel.y - (step_ - 1) / 2.0) / step_;
    if (!(gx > -1.0 && gy > -1.0 && gx < z_.cols && gy < z_.rows))
        return 0;
    const int i0 = static_cast<int>(std::floor(gx)), j0 = static_cast<int>(std::floor(gy));
    const double fx = gx - i0, fy = gy - j0;
    double wsum = 0;
    for (int dj = 0; dj <= 1; ++dj) {
        const int j = j0 + dj;
        if (j < 0 || j >= z_.rows)
            continue;
        const auto* row = z_.ptr<double>(j);
        for (int di = 0; di <= 1; ++di) {
            const int i = i0 + di;
            if (i < 0 || i >= z_.cols || !(row[i] == row[i]))
                continue;
            const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy);
            wsum += w;
            visit(i, j, w, row[i]);
        }
    }
    return wsum;
}

bool SkinModel::sample(cv::Point2d pixel, cv::Vec3d& point, cv::Vec3d& normal, double& z) const {
    cv::Vec3d p(0, 0, 0), n(0, 0, 0);
    double zs = 0;
    const double wsum = visitCell(pixel, [&](int i, int j, double w, double zn) {
        p += w * point_.at<cv::Vec3d>(j, i);
        n += w * normal_.at<cv::Vec3d>(j, i);
        zs += w * zn;
    });
    // Up to half a node beyond the scanned nodes, not further.
    if (wsum < 0.5)
        return false;
    point = p / wsum;
    normal = cv::normalize(n);
    z = zs / wsum;
    return true;
}

bool SkinModel::sampleDepth(cv::Point2d pixel, double& z) const {
    double zs = 0;
    const double wsum = visitCell(pixel, [&](int, int, double w, double zn) { zs += w * zn; });
    if (wsum < 0.5) // (as sample())
        return false;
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

void SkinModel::tileAt(cv::Point2d pixel, double& nearZ, double& steep) const {
    // Tile (0, 0) of the maps is the ring of tiles just outside the grid.
    const double gx = (pixel.x - (step_ - 1) / 2.0) / step_;
    const double gy = (pixel.y - (step_ - 1) / 2.0) / step_;
    const double tx = std::floor(gx / kTileNodes) + 1, ty = std::floor(gy / kTileNodes) + 1;
    if (!(tx >= 0 && ty >= 0 && tx < tileNearZ_.cols && ty < tileNearZ_.rows)) {
        nearZ = std::numeric_limits<double>::infinity();
        steep = 0;
        return;
    }
    const auto i = static_cast<int>(tx), j = static_cast<int>(ty);
    nearZ = tileNearZ_.at<double>(j, i);
    steep = tileSteepest_.at<double>(j, i);
}

std::optional<SurfacePoint> SkinModel::alongRay(const cv::Vec3d& origin,
                                                const cv::Vec3d& direction) const {
    if (empty())
        return std::nullopt;
    const cv::Vec3d d = cv::normalize(direction);
    if (std::abs(d[2]) < 1e-6)
        return std::nullopt;
    // The stretch of the ray within the model's depth range, marched from the near end: the
    // first step from in front of the surface to behind it brackets the first hit, refined by
    // bisection. The steps are half a millimetre near the surface and longer where no surface
    // can be met within them (Hart's sphere tracing on the tiles of the model's grid, see
    // tileNearZ_): a step moves the point's image by at most kTileNodes nodes, so it stays over
    // the current tile's neighbourhood, whose nearest depth and steepest slope bound where the
    // surface can be. Off the surface, a step that lands on it is marched again finely from
    // where it left.
    const double zLo = minZ_ - 5.0, zHi = maxZ_ + 5.0;
    double t0 = (zLo - origin[2]) / d[2], t1 = (zHi - origin[2]) / d[2];
    if (t0 > t1)
        std::swap(t0, t1);
    t0 = std::max(t0, 0.0);
    if (t1 <= t0)
        return std::nullopt;
    // Grid nodes the ray point's image crosses per millimetre of t (pinhole, 1.5x for the
    // lens's distortion and the change along a step).
    const double fx = camera_.fx(), fy = camera_.fy();
    const auto nodesPerMm = [&](const cv::Vec3d& x) {
        if (!(x[2] > 1e-3))
            return 1e9; // (not in front of the camera: half-millimetre steps)
        const double iz = 1.0 / x[2];
        const double du = fx * std::abs(d[0] - x[0] * iz * d[2]) * iz;
        const double dv = fy * std::abs(d[1] - x[1] * iz * d[2]) * iz;
        return std::max(1e-9, 1.5 * (du + dv) / step_);
    };
    // f(t) > 0: the ray point is in front of the surface along the camera ray through it.
    // Also gives the point's tile neighbourhood (nearZ = +inf: no node in it).
    const double noNode = std::numeric_limits<double>::infinity();
    const auto f = [&](const cv::Vec3d& x, double& value, double& nearZ, double& steep) {
        nearZ = noNode;
        steep = 0;
        if (!(x[2] > 0))
            return false;
        const cv::Point2d pixel = camera_.project(x);
        tileAt(pixel, nearZ, steep);
        double z = 0;
        if (!(nearZ < noNode) || !sampleDepth(pixel, z))
            return false;
        value = z - x[2];
        return true;
    };
    const auto gapAt = [&](double t, double& value) {
        double nearZ = 0, steep = 0;
        return f(origin + t * d, value, nearZ, steep);
    };
    constexpr double kStep = 0.5;
    double prevT = 0, prevF = 0;
    bool havePrev = false;
    double offFrom = -1; // the t of the last sample off the surface after a long step
    for (double t = t0; t <= t1 + kStep;) {
        const cv::Vec3d x = origin + t * d;
        double ft = 0, nearZ = 0, steep = 0;
        const bool on = f(x, ft, nearZ, steep);
        const double lateral = kTileNodes / nodesPerMm(x); // within the tile neighbourhood
        if (!on) {
            havePrev = false;
            // No node near: a whole tile; near nodes: one node, then back if it lands on them.
            const double step = std::max(kStep, nearZ < noNode ? lateral / kTileNodes : lateral);
            offFrom = step > kStep ? t : -1;
            t += step;
            continue;
        }
        if (offFrom >= 0) { // landed on the surface after a long step: march it finely
            t = offFrom + kStep;
            offFrom = -1;
            havePrev = false;
            continue;
        }
        if (havePrev && prevF > 0 && ft <= 0) {
            double a = prevT, b = t;
            for (int k = 0; k < 40 && b - a > 1e-4; ++k) {
                const double mid = 0.5 * (a + b);
                double fm = 0;
                if (!gapAt(mid, fm))
                    break;
                (fm > 0 ? a : b) = mid;
            }
            const double th = 0.5 * (a + b);
            SurfacePoint sp;
            double z = 0;
            const cv::Vec3d hit = origin + th * d;
            if (!sample(camera_.project(hit), sp.point, sp.normal, z))
                return std::nullopt;
            sp.point = hit;
            sp.distance = th;
            return sp;
        }
        prevT = t;
        prevF = ft;
        havePrev = true;
        double step = kStep;
        if (ft > 0) {
            // The gap cannot close faster than the ray descends plus the slope (at most the
            // steepest node step of a cell, 4x that where sample() divides by weights down to
            // 0.5) times the nodes crossed; nor can the ray meet the surface before its depth
            // reaches the nearest node's.
            const double closing = std::abs(d[2]) + 4.0 * steep * nodesPerMm(x);
            double safe = ft / closing;
            if (d[2] > 0 && x[2] < nearZ)
                safe = std::max(safe, (nearZ - x[2]) / d[2]);
            step = std::max(kStep, std::min(lateral, safe));
        }
        t += step;
    }
    return std::nullopt;
}

} // namespace vl::structured_light
