// skin_model.cpp
#include "pipeline/structured_light/skin_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "pipeline/structured_light/skin_reconstructor.h"

namespace vl::structured_light {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
} // namespace

// Per grid cell, the least-squares plane z = a + b dx + c dy through its points (dx, dy from
// the node's pixel), so that a partly filled cell on a slope still gives the depth at the node.
struct SkinModel::Accumulator {
    cv::Size grid;
    int step = 4;
    std::vector<std::array<double, 9>> sums; // n, sx, sy, sxx, sxy, syy, sz, sxz, syz

    Accumulator(cv::Size imageSize, int stepPx)
        : grid((imageSize.width + stepPx - 1) / stepPx, (imageSize.height + stepPx - 1) / stepPx)
        , step(stepPx)
        , sums(static_cast<size_t>(grid.area()), std::array<double, 9>{}) {}

    [[nodiscard]] double nodePixel(int i) const { return i * step + (step - 1) / 2.0; }

    void add(double px, double py, double z) {
        const int i = static_cast<int>(std::floor((px + 0.5) / step));
        const int j = static_cast<int>(std::floor((py + 0.5) / step));
        if (i < 0 || j < 0 || i >= grid.width || j >= grid.height)
            return;
        const double dx = px - nodePixel(i), dy = py - nodePixel(j);
        auto& s =
            sums[static_cast<size_t>(j) * static_cast<size_t>(grid.width) + static_cast<size_t>(i)];
        s[0] += 1;
        s[1] += dx;
        s[2] += dy;
        s[3] += dx * dx;
        s[4] += dx * dy;
        s[5] += dy * dy;
        s[6] += z;
        s[7] += dx * z;
        s[8] += dy * z;
    }

    // Depth at the node: the plane's value at (0, 0), or the mean where the plane is not
    // determined (points on a line).
    [[nodiscard]] double depth(size_t at, int minPoints) const {
        const auto& s = sums[at];
        const double n = s[0];
        if (n < std::max(1, minPoints))
            return kNaN;
        const double m00 = n, m01 = s[1], m02 = s[2], m11 = s[3], m12 = s[4], m22 = s[5];
        const double det = m00 * (m11 * m22 - m12 * m12) - m01 * (m01 * m22 - m12 * m02) +
                           m02 * (m01 * m12 - m11 * m02);
        if (n < 3 || !(std::abs(det) > 1e-6 * n * n * n))
            return s[6] / n;
        const double b0 = s[6], b1 = s[7], b2 = s[8];
        const double a = b0 * (m11 * m22 - m12 * m12) - m01 * (b1 * m22 - m12 * b2) +
                         m02 * (b1 * m12 - m11 * b2);
        return a / det;
    }
};

SkinModel SkinModel::build(const SkinCloud& cloud, const geometry::CameraModel& left,
                           const SkinModelParams& params) {
    Accumulator acc(left.size, std::max(1, params.gridStepPx));
    std::vector<cv::Point3f> extra; // points that are not in the left depth map
    if (!cloud.leftDepth.empty()) {
        for (int y = 0; y < cloud.leftDepth.rows; ++y) {
            const float* z = cloud.leftDepth.ptr<float>(y);
            for (int x = 0; x < cloud.leftDepth.cols; ++x)
                if (z[x] == z[x])
                    acc.add(x, y, z[x]);
        }
        const auto fromLeft = static_cast<size_t>(cloud.stats.leftPoints);
        for (size_t i = fromLeft; i < cloud.points.size(); ++i)
            extra.push_back(cloud.points[i]);
    } else {
        extra = cloud.points;
    }
    for (const cv::Point3f& p : extra) {
        if (!(p.z > 0))
            continue;
        const cv::Point2d px = left.project({p.x, p.y, p.z});
        acc.add(px.x, px.y, p.z);
    }
    return finish(acc, left, params);
}

SkinModel SkinModel::build(const std::vector<cv::Point3f>& points,
                           const geometry::CameraModel& left, const SkinModelParams& params) {
    Accumulator acc(left.size, std::max(1, params.gridStepPx));
    for (const cv::Point3f& p : points) {
        if (!(p.z > 0))
            continue;
        const cv::Point2d px = left.project({p.x, p.y, p.z});
        acc.add(px.x, px.y, p.z);
    }
    return finish(acc, left, params);
}

SkinModel SkinModel::finish(Accumulator& acc, const geometry::CameraModel& left,
                            const SkinModelParams& params) {
    SkinModel m;
    m.camera_ = left;
    m.params_ = params;
    m.step_ = acc.step;
    const cv::Size g = acc.grid;
    m.z_.create(g, CV_64F);
    for (int j = 0; j < g.height; ++j)
        for (int i = 0; i < g.width; ++i)
            m.z_.at<double>(j, i) = acc.depth(
                static_cast<size_t>(j) * static_cast<size_t>(g.width) + static_cast<size_t>(i),
                params.minPointsPerNode);

    const auto valid = [](double z) { return z == z; };
    // Nodes far from the median of their neighbours: errors the reconstruction let through.
    const double slope =
        std::tan(75.0 * kPi / 180.0) * acc.step / std::max(1.0, left.fx()); // per mm of depth
    cv::Mat checked = m.z_.clone();
    for (int j = 0; j < g.height; ++j)
        for (int i = 0; i < g.width; ++i) {
            const double z = m.z_.at<double>(j, i);
            if (!valid(z))
                continue;
            std::array<double, 8> nb{};
            int n = 0;
            for (int dj = -1; dj <= 1; ++dj)
                for (int di = -1; di <= 1; ++di) {
                    const int ii = i + di, jj = j + dj;
                    if ((di || dj) && ii >= 0 && jj >= 0 && ii < g.width && jj < g.height &&
                        valid(m.z_.at<double>(jj, ii)))
                        nb[static_cast<size_t>(n++)] = m.z_.at<double>(jj, ii);
                }
            if (n < 3)
                continue;
            std::nth_element(nb.begin(), nb.begin() + n / 2, nb.begin() + n);
            if (std::abs(z - nb[static_cast<size_t>(n / 2)]) > params.nodeOutlierMm + slope * z)
                checked.at<double>(j, i) = kNaN;
        }
    m.z_ = checked;

    // Fill small holes (a glint, a hair, a rejected cell) from their neighbours.
    for (int pass = 0; pass < params.fillPasses; ++pass) {
        cv::Mat next = m.z_.clone();
        for (int j = 0; j < g.height; ++j)
            for (int i = 0; i < g.width; ++i) {
                if (valid(m.z_.at<double>(j, i)))
                    continue;
                double sum = 0;
                int n = 0;
                for (int dj = -1; dj <= 1; ++dj)
                    for (int di = -1; di <= 1; ++di) {
                        const int ii = i + di, jj = j + dj;
                        if ((di || dj) && ii >= 0 && jj >= 0 && ii < g.width && jj < g.height &&
                            valid(m.z_.at<double>(jj, ii))) {
                            sum += m.z_.at<double>(jj, ii);
                            ++n;
                        }
                    }
                if (n >= params.fillMinNeighbours)
                    next.at<double>(j, i) = sum / n;
            }
        m.z_ = next;
    }

    // Node points along the left camera's rays.
    std::vector<cv::Point2f> pixels, normalized;
    pixels.reserve(static_cast<size_t>(g.area()));
    for (int j = 0; j < g.height; ++j)
        for (int i = 0; i < g.width; ++i)
            pixels.emplace_back(static_cast<float>(acc.nodePixel(i)),
                                static_cast<float>(acc.nodePixel(j)));
    left.undistort(pixels, normalized);
    m.point_.create(g, CV_64FC3);
    m.normal_.create(g, CV_64FC3);
    m.minZ_ = std::numeric_limits<double>::max();
    m.maxZ_ = std::numeric_limits<double>::lowest();
    for (int j = 0; j < g.height; ++j)
        for (int i = 0; i < g.width; ++i) {
            const double z = m.z_.at<double>(j, i);
            const cv::Point2f& n =
                normalized[static_cast<size_t>(j) * static_cast<size_t>(g.width) +
                           static_cast<size_t>(i)];
            m.point_.at<cv::Vec3d>(j, i) = cv::Vec3d(n.x * z, n.y * z, z);
            if (valid(z)) {
                ++m.validNodes_;
                m.minZ_ = std::min(m.minZ_, z);
                m.maxZ_ = std::max(m.maxZ_, z);
            }
        }
    // Normals from the neighbouring nodes (central differences, one-sided at edges), turned
    // towards the camera.
    const auto nodeAt = [&](int i, int j, cv::Vec3d& out) {
        if (i < 0 || j < 0 || i >= g.width || j >= g.height || !valid(m.z_.at<double>(j, i)))
            return false;
        out = m.point_.at<cv::Vec3d>(j, i);
        return true;
    };
    for (int j = 0; j < g.height; ++j)
        for (int i = 0; i < g.width; ++i) {
            cv::Vec3d c, a, b, nrm(kNaN, kNaN, kNaN);
            if (nodeAt(i, j, c)) {
                cv::Vec3d dx, dy;
                bool hx = true, hy = true;
                if (nodeAt(i + 1, j, a) && nodeAt(i - 1, j, b))
                    dx = a - b;
                else if (nodeAt(i + 1, j, a))
                    dx = a - c;
                else if (nodeAt(i - 1, j, b))
                    dx = c - b;
                else
                    hx = false;
                if (nodeAt(i, j + 1, a) && nodeAt(i, j - 1, b))
                    dy = a - b;
                else if (nodeAt(i, j + 1, a))
                    dy = a - c;
                else if (nodeAt(i, j - 1, b))
                    dy = c - b;
                else
                    hy = false;
                if (hx && hy) {
                    cv::Vec3d n = dx.cross(dy);
                    const double len = cv::norm(n);
                    if (len > 0) {
                        n /= len;
                        nrm = n.dot(c) > 0 ? -n : n; // towards the camera at the origin
                    }
                }
                if (!(nrm[0] == nrm[0])) // too few neighbours: facing the camera
                    nrm = -cv::normalize(c);
            }
            m.normal_.at<cv::Vec3d>(j, i) = nrm;
        }
    return m;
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
