// vein_tree.cpp - growing the veins by a steered random walk, and tracing rays past them.
#include "hal/sim/vein_tree.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vl::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kSpacing = 0.5; // mm between centreline samples
// Design depths below the smoothed skin; the true depth (to the real, bumpier skin) then stays
// within 1-5 mm but for rare corrections.
constexpr double kMinDesignDepth = 1.3;
constexpr double kMaxDesignDepth = 4.7;

struct Control {
    cv::Vec2d uv;
    double depth;
};

double wrapAngle(double a) {
    while (a > std::numbers::pi)
        a -= 2 * std::numbers::pi;
    while (a < -std::numbers::pi)
        a += 2 * std::numbers::pi;
    return a;
}

// Catmull-Rom through the control points (u, v and depth), about kSpacing apart.
std::vector<Control> smoothPath(const std::vector<Control>& c) {
    std::vector<Control> out;
    const size_t n = c.size();
    for (size_t i = 0; i + 1 < n; ++i) {
        const Control& p0 = c[i == 0 ? 0 : i - 1];
        const Control& p1 = c[i];
        const Control& p2 = c[i + 1];
        const Control& p3 = c[std::min(i + 2, n - 1)];
        const int steps =
            std::max(1, static_cast<int>(std::ceil(cv::norm(p2.uv - p1.uv) / kSpacing)));
        for (int k = 0; k < steps; ++k) {
            const double t = static_cast<double>(k) / steps, t2 = t * t, t3 = t2 * t;
            const double w0 = 0.5 * (-t3 + 2 * t2 - t), w1 = 0.5 * (3 * t3 - 5 * t2 + 2);
            const double w2 = 0.5 * (-3 * t3 + 4 * t2 + t), w3 = 0.5 * (t3 - t2);
            out.push_back({w0 * p0.uv + w1 * p1.uv + w2 * p2.uv + w3 * p3.uv,
                           w0 * p0.depth + w1 * p1.depth + w2 * p2.depth + w3 * p3.depth});
        }
    }
    out.push_back(c.back());
    for (Control& p : out) // Catmull-Rom may overshoot the depth range slightly
        p.depth = std::clamp(p.depth, kMinDesignDepth, kMaxDesignDepth);
    return out;
}

// The skin averaged over about 6 mm (a 5x5 stencil, 1.5 mm apart).
cv::Vec3d smoothSkin(const HeightField& skin, double u, double v) {
    double h = 0;
    for (int j = -2; j <= 2; ++j)
        for (int i = -2; i <= 2; ++i)
            h += skin.height(u + 1.5 * i, v + 1.5 * j);
    return {u, v, -h / 25};
}

cv::Vec3d smoothSkinNormal(const HeightField& skin, double u, double v) {
    constexpr double e = 0.5;
    const double hu = (smoothSkin(skin, u + e, v)[2] - smoothSkin(skin, u - e, v)[2]) / (2 * e);
    const double hv = (smoothSkin(skin, u, v + e)[2] - smoothSkin(skin, u, v - e)[2]) / (2 * e);
    // z = -h, so dz/du = -dh/du; the outward normal is (-h_u, -h_v, -1) normalised.
    return cv::normalize(cv::Vec3d(hu, hv, -1.0));
}

double trueDepth(const HeightField& skin, const cv::Vec3d& p) {
    const cv::Vec2d cp = skin.closestUv(p);
    return cv::norm(p - skin.point(cp[0], cp[1]));
}

// x inside [lo, hi], smoothly: ~x well inside, saturating over about k at either end.
double softClamp(double x, double lo, double hi, double k) {
    const double upper = hi - k * std::log1p(std::exp((hi - x) / k));
    return lo + k * std::log1p(std::exp((upper - lo) / k));
}

double boxGauss(double rho, double r, double sigma) {
    const double k = 1.0 / (std::numbers::sqrt2 * sigma);
    return 0.5 * (std::erf((r - rho) * k) + std::erf((r + rho) * k));
}

} // namespace

double veinContrast(const VeinOptics& o, double radius, double depth) {
    return o.maxContrast * (1 - std::exp(-2 * radius / o.sizeMm)) *
           std::exp(-(depth - 1) / o.attenuationMm);
}

VeinTree::VeinTree(std::vector<Vein> veins, const VeinOptics& optics)
    : veins_(std::move(veins))
    , optics_(optics) {
    buildGrid();
}

VeinTree VeinTree::generate(const HandShape& hand, const HeightField& skin,
                            const VeinOptics& optics, SimRandom& rng) {
    // A tree that lost veins where they ended early may fall below three: draw again (the
    // stream continues, so this stays deterministic).
    std::vector<Vein> veins;
    for (int attempt = 0; attempt < 20 && veins.size() < 3; ++attempt)
        veins = growVeins(hand, skin, optics, rng);
    return VeinTree(std::move(veins), optics);
}

std::vector<Vein> VeinTree::growVeins(const HandShape& hand, const HeightField& skin,
                                      const VeinOptics& optics, SimRandom& rng) {
    const int wanted = rng.uniformInt(3, 8);
    const double side = hand.side();
    const double b = hand.halfWidth();
    // Gaps between the knuckles, where the dorsal metacarpal veins run.
    std::vector<cv::Vec2d> gaps;
    const auto& knuckles = hand.knuckles();
    for (size_t i = 0; i + 1 < knuckles.size(); ++i)
        gaps.push_back(
            {hand.knuckleU() - 12, 0.5 * (knuckles[i].centre[1] + knuckles[i + 1].centre[1])});
    gaps.push_back({hand.knuckleU() - 14, knuckles.back().centre[1] + side * 6});
    gaps.push_back({hand.knuckleU() - 14, knuckles.front().centre[1] - side * 4});

    struct Path {
        std::vector<Control> points; // smoothed, kSpacing apart
        double radius0;
        int parent, parentIndex;
    };
    std::vector<Path> paths;

    auto grow = [&](Control start, double heading, cv::Vec2d target, double maxLength,
                    double ownDepth) {
        std::vector<Control> c{start};
        double length = 0;
        const double wavelength = rng.uniform(30, 80);
        const double amplitude = rng.uniform(0.3, 1.0);
        const double phase = rng.uniform(0, 2 * std::numbers::pi);
        while (length < maxLength) {
            const cv::Vec2d to = target - c.back().uv;
            if (cv::norm(to) < 4)
                break;
            const double want = std::atan2(to[1], to[0]);
            heading += 0.2 * wrapAngle(want - heading) + rng.normal(0, 9 * kDeg);
            const cv::Vec2d next =
                c.back().uv + 3.0 * cv::Vec2d(std::cos(heading), std::sin(heading));
            if (!hand.veinAllowed(next[0], next[1]))
                break;
            length += 3.0;
            // Branches start at their parent's depth and settle to their own over ~10 mm.
            const double blend = std::min(1.0, length / 10.0);
            const double d =
                (1 - blend) * start.depth +
                blend * (ownDepth +
                         amplitude * std::sin(2 * std::numbers::pi * length / wavelength + phase));
            c.push_back({next, std::clamp(d, kMinDesignDepth, kMaxDesignDepth)});
        }
        return c;
    };

    const int trunks = wanted >= 5 && rng.chance(0.6) ? 2 : 1;
    for (int attempt = 0; attempt < 200 && static_cast<int>(paths.size()) < wanted; ++attempt) {
        const bool trunk = static_cast<int>(paths.size()) < trunks;
        Control start{};
        double heading = 0;
        int parent = -1, parentIndex = -1;
        double radius = 0;
        // Most dorsal hand veins run 1-3 mm deep; some branches dive deeper.
        double ownDepth = trunk ? rng.uniform(1.3, 3.0) : rng.uniform(1.3, 4.5);
        if (trunk) {
            // Cephalic (thumb side) or basilic (little-finger side) vein, up from the wrist.
            const double sideSign = paths.empty() ? side : -side;
            const double u = hand.wristU() - rng.uniform(0, 30);
            const double v = sideSign * b * rng.uniform(0.05, 0.3);
            start = {{u, v}, ownDepth};
            if (!hand.veinAllowed(u, v))
                continue;
            heading = rng.normal(0, 8 * kDeg);
            radius = rng.uniform(1.25, 2.0);
        } else {
            parent = rng.uniformInt(0, static_cast<int>(paths.size()) - 1);
            const Path& p = paths[static_cast<size_t>(parent)];
            const auto n = static_cast<int>(p.points.size());
            if (n < 30)
                continue;
            parentIndex = static_cast<int>(n * rng.uniform(0.2, 0.75));
            start = p.points[static_cast<size_t>(parentIndex)];
            const cv::Vec2d t = p.points[static_cast<size_t>(std::min(parentIndex + 2, n - 1))].uv -
                                p.points[static_cast<size_t>(std::max(parentIndex - 2, 0))].uv;
            const double turnSign = rng.sign();
            const double turn = turnSign * rng.uniform(25, 50) * kDeg;
            heading = std::atan2(t[1], t[0]) + turn;
            const double parentRadius = p.radius0 * (1 - 0.15 * parentIndex / n);
            radius = rng.uniform(0.75, std::max(0.76, std::min(1.4, parentRadius)));
        }
        // Steer towards the gap whose direction fits the heading best.
        cv::Vec2d target = gaps.front();
        double best = 1e9;
        for (const cv::Vec2d& g : gaps) {
            const cv::Vec2d to = g - start.uv;
            const double miss = std::abs(wrapAngle(std::atan2(to[1], to[0]) - heading));
            if (miss < best) {
                best = miss;
                target = g;
            }
        }
        const double maxLength = trunk ? rng.uniform(60, 120) : rng.uniform(18, 55);
        std::vector<Control> c = grow(start, heading, target, maxLength, ownDepth);
        if (c.size() < 5)
            continue;
        paths.push_back({smoothPath(c), radius, parent, parentIndex});
    }

    std::vector<Vein> veins;
    std::vector<int> remap; // path index -> vein id (-1: dropped)
    for (size_t i = 0; i < paths.size(); ++i) {
        const Path& p = paths[i];
        Vein v;
        v.id = static_cast<int>(i);
        v.parent = p.parent;
        v.parentIndex = p.parentIndex;
        const auto n = static_cast<double>(p.points.size());
        for (size_t k = 0; k < p.points.size(); ++k) {
            const Control& c = p.points[k];
            // Veins follow the skin's broad shape, not its small bumps: place them below a
            // smoothed skin (so a vein stays smooth where it crosses a tendon ridge), then measure
            // the true depth, the distance to the nearest point of the real skin, and keep it in
            // 1..5 mm by a nudge along that skin's normal.
            const cv::Vec3d smoothPoint = smoothSkin(skin, c.uv[0], c.uv[1]);
            const cv::Vec3d smoothNormal = smoothSkinNormal(skin, c.uv[0], c.uv[1]);
            VeinSample vs;
            vs.point = smoothPoint - c.depth * smoothNormal;
            vs.radius = std::max(0.75, p.radius0 * (1 - 0.15 * static_cast<double>(k) / n));
            // Where a bump of the real skin (a tendon, a knuckle) still takes the true depth out
            // of 1-5 mm, a soft clamp brings it back, moving along the smooth normal (a hard
            // clamp would put a kink in the vein where it starts to act).
            vs.depth = trueDepth(skin, vs.point);
            if (vs.depth < 1.25 || vs.depth > 4.75) {
                const double target = softClamp(vs.depth, 1.0, 5.0, 0.1);
                for (int it = 0; it < 6; ++it) {
                    vs.depth = trueDepth(skin, vs.point);
                    if (std::abs(vs.depth - target) < 1e-9)
                        break;
                    vs.point += (vs.depth - target) * smoothNormal; // outward: shallower
                }
                vs.depth = trueDepth(skin, vs.point);
            }
            vs.contrast = veinContrast(optics, vs.radius, vs.depth);
            vs.sigma = optics.blurBaseMm + optics.blurPerMm * vs.depth;
            // Where the skin above is too uneven for that (the true depth jumps where the
            // nearest skin point changes side in a hollow), the vein ends: it dives out of sight.
            bool ends = vs.depth < 1.0 - 1e-6 || vs.depth > 5.0 + 1e-6;
            if (!ends && v.samples.size() >= 2) {
                const cv::Vec3d before =
                    v.samples.back().point - v.samples[v.samples.size() - 2].point;
                const cv::Vec3d after = vs.point - v.samples.back().point;
                ends = before.dot(after) < std::cos(12 * kDeg) * cv::norm(before) * cv::norm(after);
            }
            if (ends)
                break;
            v.samples.push_back(vs);
        }
        // A branch starts exactly at its parent's sample, which must still exist.
        if (p.parent >= 0) {
            const int parent = remap[static_cast<size_t>(p.parent)];
            if (parent < 0 ||
                p.parentIndex >=
                    static_cast<int>(veins[static_cast<size_t>(parent)].samples.size())) {
                remap.push_back(-1);
                continue;
            }
            v.parent = parent;
            v.samples.front() =
                veins[static_cast<size_t>(parent)].samples[static_cast<size_t>(p.parentIndex)];
        }
        if (v.samples.size() < 10) {
            remap.push_back(-1);
            continue;
        }
        v.id = static_cast<int>(veins.size());
        remap.push_back(v.id);
        veins.push_back(std::move(v));
    }
    return veins;
}

void VeinTree::buildGrid() {
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9, reachMax = 0;
    auto reachOf = [](const VeinSample& s) {
        return s.radius + 4 * s.sigma + kTraceLengthMm * 0.6;
    };
    for (const Vein& v : veins_)
        for (const VeinSample& s : v.samples) {
            u0 = std::min(u0, s.point[0]);
            u1 = std::max(u1, s.point[0]);
            v0 = std::min(v0, s.point[1]);
            v1 = std::max(v1, s.point[1]);
            reachMax = std::max(reachMax, reachOf(s));
        }
    if (veins_.empty())
        return;
    origin_ = {u0 - reachMax - cell_, v0 - reachMax - cell_};
    cols_ = static_cast<int>(std::ceil((u1 - u0 + 2 * reachMax) / cell_)) + 3;
    rows_ = static_cast<int>(std::ceil((v1 - v0 + 2 * reachMax) / cell_)) + 3;
    cells_.assign(static_cast<size_t>(cols_) * static_cast<size_t>(rows_), {});
    for (size_t vi = 0; vi < veins_.size(); ++vi) {
        const auto& s = veins_[vi].samples;
        for (size_t k = 0; k + 1 < s.size(); ++k) {
            const double reach = std::max(reachOf(s[k]), reachOf(s[k + 1]));
            const double lo_u = std::min(s[k].point[0], s[k + 1].point[0]) - reach;
            const double hi_u = std::max(s[k].point[0], s[k + 1].point[0]) + reach;
            const double lo_v = std::min(s[k].point[1], s[k + 1].point[1]) - reach;
            const double hi_v = std::max(s[k].point[1], s[k + 1].point[1]) + reach;
            const int c0 = std::max(0, static_cast<int>((lo_u - origin_.x) / cell_));
            const int c1 = std::min(cols_ - 1, static_cast<int>((hi_u - origin_.x) / cell_));
            const int r0 = std::max(0, static_cast<int>((lo_v - origin_.y) / cell_));
            const int r1 = std::min(rows_ - 1, static_cast<int>((hi_v - origin_.y) / cell_));
            for (int r = r0; r <= r1; ++r)
                for (int c = c0; c <= c1; ++c) {
                    auto& list = cells_[static_cast<size_t>(r) * static_cast<size_t>(cols_) +
                                        static_cast<size_t>(c)];
                    const int vein = static_cast<int>(vi), seg = static_cast<int>(k);
                    if (!list.empty() && list.back().vein == vein)
                        list.back().last = std::max(list.back().last, seg);
                    else
                        list.push_back({vein, seg, seg});
                }
        }
    }
}

double VeinTree::segmentDistance(int vein, int k, const cv::Vec3d& p0, const cv::Vec3d& p1,
                                 double& s) const {
    const auto& samples = veins_[static_cast<size_t>(vein)].samples;
    const cv::Vec3d a = samples[static_cast<size_t>(k)].point;
    const cv::Vec3d d1 = samples[static_cast<size_t>(k) + 1].point - a;
    const cv::Vec3d d2 = p1 - p0;
    const cv::Vec3d r = a - p0;
    const double aa = d1.dot(d1), e = d2.dot(d2), f = d2.dot(r);
    const double c = d1.dot(r), bb = d1.dot(d2);
    const double denom = aa * e - bb * bb;
    s = denom > 1e-14 ? std::clamp((bb * f - c * e) / denom, 0.0, 1.0) : 0.0;
    double t = (bb * s + f) / e;
    if (t < 0) {
        t = 0;
        s = std::clamp(-c / aa, 0.0, 1.0);
    } else if (t > 1) {
        t = 1;
        s = std::clamp((bb - c) / aa, 0.0, 1.0);
    }
    return cv::norm(a + s * d1 - (p0 + t * d2));
}

VeinTrace VeinTree::trace(const cv::Vec3d& entry, const cv::Vec3d& dir, double length,
                          int* cache) const {
    VeinTrace out;
    if (cells_.empty())
        return out;
    const int c = static_cast<int>((entry[0] - origin_.x) / cell_);
    const int r = static_cast<int>((entry[1] - origin_.y) / cell_);
    if (c < 0 || r < 0 || c >= cols_ || r >= rows_)
        return out;
    const cv::Vec3d exit = entry + length * dir;
    for (const Range& range :
         cells_[static_cast<size_t>(r) * static_cast<size_t>(cols_) + static_cast<size_t>(c)]) {
        int k = cache[range.vein];
        double s = 0;
        double best = 0;
        if (k < range.first || k > range.last) {
            // Coarse scan, then the descent below refines it.
            best = 1e300;
            for (int j = range.first; j <= range.last; j += 4) {
                double sj = 0;
                const double dj = segmentDistance(range.vein, j, entry, exit, sj);
                if (dj < best) {
                    best = dj;
                    k = j;
                }
            }
        }
        best = segmentDistance(range.vein, k, entry, exit, s);
        for (;;) {
            double sn = 0;
            if (k > range.first) {
                const double dn = segmentDistance(range.vein, k - 1, entry, exit, sn);
                if (dn < best) {
                    best = dn;
                    s = sn;
                    --k;
                    continue;
                }
            }
            if (k < range.last) {
                const double dn = segmentDistance(range.vein, k + 1, entry, exit, sn);
                if (dn < best) {
                    best = dn;
                    s = sn;
                    ++k;
                    continue;
                }
            }
            break;
        }
        cache[range.vein] = k;
        const auto& samples = veins_[static_cast<size_t>(range.vein)].samples;
        const VeinSample& a = samples[static_cast<size_t>(k)];
        const VeinSample& b = samples[static_cast<size_t>(k) + 1];
        const double radius = a.radius + s * (b.radius - a.radius);
        const double sigma = a.sigma + s * (b.sigma - a.sigma);
        const double contrast = a.contrast + s * (b.contrast - a.contrast);
        if (best > radius + 4 * sigma)
            continue;
        const double dark = contrast * boxGauss(best, radius, sigma) / boxGauss(0, radius, sigma);
        out.transmission *= 1 - dark;
        if (best <= radius) {
            out.inTube = true;
            if (contrast >= optics_.visibilityFloor)
                out.visible = true;
        }
    }
    return out;
}

} // namespace vl::sim
