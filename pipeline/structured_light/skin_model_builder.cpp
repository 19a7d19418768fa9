// skin_model_builder.cpp
#include "pipeline/structured_light/skin_model_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/structured_light/skin_reconstructor.h"

namespace vl::structured_light {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
bool valid(double z) {
    return z == z;
}
} // namespace

SkinModelBuilder::SkinModelBuilder(const geometry::CameraModel& left, const SkinModelParams& params)
    : camera_(left)
    , params_(params)
    , step_(std::max(1, params.gridStepPx))
    , grid_((left.size.width + step_ - 1) / step_, (left.size.height + step_ - 1) / step_)
    , sums_(static_cast<size_t>(grid_.area())) {
    std::vector<cv::Point2f> pixels;
    pixels.reserve(static_cast<size_t>(grid_.area()));
    for (int j = 0; j < grid_.height; ++j)
        for (int i = 0; i < grid_.width; ++i)
            pixels.emplace_back(static_cast<float>(nodePixel(i)), static_cast<float>(nodePixel(j)));
    camera_.undistort(pixels, nodeRays_);
    depth_.create(grid_, CV_64F);
    scratch_.create(grid_, CV_64F);
}

void SkinModelBuilder::clear() {
    std::fill(sums_.begin(), sums_.end(), std::array<float, 9>{});
}

void SkinModelBuilder::add(double px, double py, float z) {
    const int i = static_cast<int>(std::floor((px + 0.5) / step_));
    const int j = static_cast<int>(std::floor((py + 0.5) / step_));
    if (i < 0 || j < 0 || i >= grid_.width || j >= grid_.height)
        return;
    const auto dx = static_cast<float>(px - nodePixel(i)),
               dy = static_cast<float>(py - nodePixel(j));
    auto& s =
        sums_[static_cast<size_t>(j) * static_cast<size_t>(grid_.width) + static_cast<size_t>(i)];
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

void SkinModelBuilder::addPoints(std::span<const cv::Point3f> points) {
    for (const cv::Point3f& p : points) {
        if (!(p.z > 0))
            continue;
        const cv::Point2d px = camera_.project({p.x, p.y, p.z});
        add(px.x, px.y, p.z);
    }
}

SkinModel SkinModelBuilder::build(const SkinCloud& cloud) {
    clear();
    if (cloud.leftDepth.size() == camera_.size) {
        // The cell of a pixel row, and its offsets, step by step along the row: pixel x is in
        // node column x / step at dx = x % step - (step - 1) / 2 (what add() computes, exactly).
        const int w = cloud.leftDepth.cols;
        const float half = static_cast<float>(step_ - 1) / 2.0f;
        for (int y = 0; y < cloud.leftDepth.rows; ++y) {
            const float* z = cloud.leftDepth.ptr<float>(y);
            const int j = y / step_;
            if (j >= grid_.height)
                break;
            const float dy = static_cast<float>(y % step_) - half;
            std::array<float, 9>* row =
                &sums_[static_cast<size_t>(j) * static_cast<size_t>(grid_.width)];
            for (int x0 = 0, i = 0; x0 < w && i < grid_.width; x0 += step_, ++i) {
                std::array<float, 9>& s = row[i];
                const int x1 = std::min(w, x0 + step_);
                for (int x = x0; x < x1; ++x) {
                    const float zx = z[x];
                    if (!(zx == zx))
                        continue;
                    const float dx = static_cast<float>(x - x0) - half;
                    s[0] += 1;
                    s[1] += dx;
                    s[2] += dy;
                    s[3] += dx * dx;
                    s[4] += dx * dy;
                    s[5] += dy * dy;
                    s[6] += zx;
                    s[7] += dx * zx;
                    s[8] += dy * zx;
                }
            }
        }
        const auto fromLeft =
            std::min(cloud.points.size(), static_cast<size_t>(cloud.stats.leftPoints));
        addPoints(std::span(cloud.points).subspan(fromLeft));
    } else {
        addPoints(cloud.points);
    }
    return finish();
}

SkinModel SkinModelBuilder::build(std::span<const cv::Point3f> points) {
    clear();
    addPoints(points);
    return finish();
}

// Depth at the node: the plane's value at (0, 0), or the mean where the plane is not
// determined (points on a line).
double SkinModelBuilder::nodeDepth(size_t at) const {
    const auto& s = sums_[at];
    const double n = s[0];
    if (n < std::max(1, params_.minPointsPerNode))
        return kNaN;
    const double m01 = s[1], m02 = s[2], m11 = s[3], m12 = s[4], m22 = s[5];
    const double c00 = m11 * m22 - m12 * m12;
    const double det = n * c00 - m01 * (m01 * m22 - m12 * m02) + m02 * (m01 * m12 - m11 * m02);
    if (n < 3 || !(std::abs(det) > 1e-6 * n * n * n))
        return s[6] / n;
    const double b0 = s[6], b1 = s[7], b2 = s[8];
    return (b0 * c00 - m01 * (b1 * m22 - m12 * b2) + m02 * (b1 * m12 - m11 * b2)) / det;
}

SkinModel SkinModelBuilder::finish() {
    const cv::Size g = grid_;
    const auto at = [&](int i, int j) {
        return static_cast<size_t>(j) * static_cast<size_t>(g.width) + static_cast<size_t>(i);
    };
    for (int j = 0; j < g.height; ++j)
        for (int i = 0; i < g.width; ++i)
            depth_.at<double>(j, i) = nodeDepth(at(i, j));

    // Nodes far from the median of their neighbours: errors the reconstruction let through.
    const double slope = std::tan(75.0 * kPi / 180.0) * step_ / std::max(1.0, camera_.fx());
    depth_.copyTo(scratch_);
    for (int j = 0; j < g.height; ++j)
        for (int i = 0; i < g.width; ++i) {
            const double z = depth_.at<double>(j, i);
            if (!valid(z))
                continue;
            std::array<double, 8> nb{};
            int n = 0;
            for (int dj = -1; dj <= 1; ++dj)
                for (int di = -1; di <= 1; ++di) {
                    const int ii = i + di, jj = j + dj;
                    if ((di || dj) && ii >= 0 && jj >= 0 && ii < g.width && jj < g.height &&
                        valid(depth_.at<double>(jj, ii)))
                        nb[static_cast<size_t>(n++)] = depth_.at<double>(jj, ii);
                }
            if (n < 3)
                continue;
            std::nth_element(nb.begin(), nb.begin() + n / 2, nb.begin() + n);
            if (std::abs(z - nb[static_cast<size_t>(n / 2)]) > params_.nodeOutlierMm + slope * z)
                scratch_.at<double>(j, i) = kNaN;
        }
    std::swap(depth_, scratch_);

    // Fill small holes (a glint, a hair, a rejected cell) from their neighbours.
    for (int pass = 0; pass < params_.fillPasses; ++pass) {
        depth_.copyTo(scratch_);
        for (int j = 0; j < g.height; ++j)
            for (int i = 0; i < g.width; ++i) {
                if (valid(depth_.at<double>(j, i)))
                    continue;
                double sum = 0;
                int n = 0;
                for (int dj = -1; dj <= 1; ++dj)
                    for (int di = -1; di <= 1; ++di) {
                        const int ii = i + di, jj = j + dj;
                        if ((di || dj) && ii >= 0 && jj >= 0 && ii < g.width && jj < g.height &&
                            valid(depth_.at<double>(jj, ii))) {
                            sum += depth_.at<double>(jj, ii);
                            ++n;
                        }
                    }
                if (n >= params_.fillMinNeighbours)
                    scratch_.at<double>(j, i) = sum / n;
            }
        std::swap(depth_, scratch_);
    }

    SkinModel m;
    m.camera_ = camera_;
    m.params_ = params_;
    m.step_ = step_;
    depth_.copyTo(m.z_);
    m.point_.create(g, CV_64FC3);
    m.normal_.create(g, CV_64FC3);
    m.minZ_ = std::numeric_limits<double>::max();
    m.maxZ_ = std::numeric_limits<double>::lowest();
    for (int j = 0; j < g.height; ++j)
        for (int i = 0; i < g.width; ++i) {
            const double z = m.z_.at<double>(j, i);
            const cv::Point2f& n = nodeRays_[at(i, j)];
            m.point_.at<cv::Vec3d>(j, i) = cv::Vec3d(n.x * z, n.y * z, z);
            if (valid(z)) {
                ++m.validNodes_;
                m.minZ_ = std::min(m.minZ_, z);
                m.maxZ_ = std::max(m.maxZ_, z);
            }
        }
    // alongRay()'s tiles (skin_model.h): a cell belongs to the tile of its top-left node (the
    // tile a point reading it lies in), then each tile takes its eight neighbours' too.
    constexpr int kT = SkinModel::kTileNodes;
    const double inf = std::numeric_limits<double>::infinity();
    const cv::Size tiles((g.width + kT - 1) / kT + 2, (g.height + kT - 1) / kT + 2);
    tileNearZ_.create(tiles, CV_64F); // (the builder's: a scan allocates only its model)
    tileSteepest_.create(tiles, CV_64F);
    for (int j = 0; j < tiles.height; ++j) { // (cv::Mat::setTo allocates a scratch buffer)
        std::fill_n(tileNearZ_.ptr<double>(j), tiles.width, inf);
        std::fill_n(tileSteepest_.ptr<double>(j), tiles.width, 0.0);
    }
    const auto nodeZ = [&](int i, int j) {
        return i < 0 || j < 0 || i >= g.width || j >= g.height ? kNaN : m.z_.at<double>(j, i);
    };
    const auto tileOf = [&](int node) { return (node < 0 ? -1 : node / kT) + 1; };
    for (int j = -1; j < g.height; ++j)
        for (int i = -1; i < g.width; ++i) {
            const double c[4] = {nodeZ(i, j), nodeZ(i + 1, j), nodeZ(i, j + 1),
                                 nodeZ(i + 1, j + 1)};
            double lo = inf, hi = -inf;
            for (const double z : c)
                if (valid(z)) {
                    lo = std::min(lo, z);
                    hi = std::max(hi, z);
                }
            if (!(lo < inf))
                continue;
            double& n = tileNearZ_.at<double>(tileOf(j), tileOf(i));
            double& st = tileSteepest_.at<double>(tileOf(j), tileOf(i));
            n = std::min(n, lo);
            st = std::max(st, hi - lo); // the largest step between two of its nodes
        }
    m.tileNearZ_.create(tiles, CV_64F);
    m.tileSteepest_.create(tiles, CV_64F);
    for (int j = 0; j < tiles.height; ++j)
        for (int i = 0; i < tiles.width; ++i) {
            double n = inf, st = 0;
            for (int y = std::max(0, j - 1); y <= std::min(tiles.height - 1, j + 1); ++y)
                for (int x = std::max(0, i - 1); x <= std::min(tiles.width - 1, i + 1); ++x) {
                    n = std::min(n, tileNearZ_.at<double>(y, x));
                    st = std::max(st, tileSteepest_.at<double>(y, x));
                }
            m.tileNearZ_.at<double>(j, i) = n;
            m.tileSteepest_.at<double>(j, i) = st;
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
                if (!valid(nrm[0])) // too few neighbours: facing the camera
                    nrm = -cv::normalize(c);
            }
            m.normal_.at<cv::Vec3d>(j, i) = nrm;
        }
    return m;
}

} // namespace vl::structured_light
