// height_field.cpp - bicubic evaluation, marching + Illinois refinement, Gauss-Newton projection.
#include "hal/sim/height_field.h"

#include <algorithm>
#include <cmath>

namespace vl::sim {

HeightField::HeightField(double u0, double v0, double step, int nu, int nv,
                         const std::function<double(double, double)>& height)
    : u0_(u0)
    , v0_(v0)
    , step_(step)
    , inv_(1.0 / step)
    , nu_(nu)
    , nv_(nv)
    , h_(static_cast<size_t>(nu) * static_cast<size_t>(nv)) {
    minH_ = 1e300;
    maxH_ = -1e300;
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const auto value = static_cast<float>(height(u0 + i * step, v0 + j * step));
            h_[static_cast<size_t>(j) * static_cast<size_t>(nu) + static_cast<size_t>(i)] = value;
            minH_ = std::min(minH_, static_cast<double>(value));
            maxH_ = std::max(maxH_, static_cast<double>(value));
        }
    // Catmull-Rom overshoots the samples slightly near sharp bends; keep a margin so that the
    // slab [minH, maxH] really bounds the interpolant.
    const double margin = 0.05 * (maxH_ - minH_) + 0.1;
    minH_ -= margin;
    maxH_ += margin;
    buildCoarse();
}

void HeightField::buildCoarse() {
    // Level 1 from the samples (each cell widened by the bicubic support), level 2 from level 1.
    fine_.cells = kCoarse;
    fine_.cu = (nu_ + kCoarse - 1) / kCoarse;
    fine_.cv = (nv_ + kCoarse - 1) / kCoarse;
    fine_.max.assign(static_cast<size_t>(fine_.cu) * static_cast<size_t>(fine_.cv), 0.0f);
    for (int cj = 0; cj < fine_.cv; ++cj)
        for (int ci = 0; ci < fine_.cu; ++ci) {
            // Catmull-Rom overshoots its samples by at most a fraction of their spread.
            float lo = 1e30f, hi = -1e30f;
            const int j0 = std::max(0, cj * kCoarse - 2),
                      j1 = std::min(nv_ - 1, (cj + 1) * kCoarse + 2);
            const int i0 = std::max(0, ci * kCoarse - 2),
                      i1 = std::min(nu_ - 1, (ci + 1) * kCoarse + 2);
            for (int j = j0; j <= j1; ++j)
                for (int i = i0; i <= i1; ++i) {
                    const float v = h_[static_cast<size_t>(j) * static_cast<size_t>(nu_) +
                                       static_cast<size_t>(i)];
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
            fine_.max[static_cast<size_t>(cj) * static_cast<size_t>(fine_.cu) +
                      static_cast<size_t>(ci)] = hi + 0.2f * (hi - lo) + 0.02f;
        }
    coarse_.cells = kCoarse * kCoarse;
    coarse_.cu = (fine_.cu + kCoarse - 1) / kCoarse;
    coarse_.cv = (fine_.cv + kCoarse - 1) / kCoarse;
    coarse_.max.assign(static_cast<size_t>(coarse_.cu) * static_cast<size_t>(coarse_.cv), -1e30f);
    for (int cj = 0; cj < fine_.cv; ++cj)
        for (int ci = 0; ci < fine_.cu; ++ci) {
            float& m =
                coarse_.max[static_cast<size_t>(cj / kCoarse) * static_cast<size_t>(coarse_.cu) +
                            static_cast<size_t>(ci / kCoarse)];
            m = std::max(m, fine_.max[static_cast<size_t>(cj) * static_cast<size_t>(fine_.cu) +
                                      static_cast<size_t>(ci)]);
        }
}

double HeightField::levelMax(const MaxLevel& level, double ua, double va, double ub,
                             double vb) const {
    const double cellSize = step_ * level.cells;
    const int i0 = std::clamp(static_cast<int>(std::floor((std::min(ua, ub) - u0_) / cellSize)), 0,
                              level.cu - 1);
    const int i1 = std::clamp(static_cast<int>(std::floor((std::max(ua, ub) - u0_) / cellSize)), 0,
                              level.cu - 1);
    const int j0 = std::clamp(static_cast<int>(std::floor((std::min(va, vb) - v0_) / cellSize)), 0,
                              level.cv - 1);
    const int j1 = std::clamp(static_cast<int>(std::floor((std::max(va, vb) - v0_) / cellSize)), 0,
                              level.cv - 1);
    float m = -1e30f;
    for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
            m = std::max(m, level.max[static_cast<size_t>(j) * static_cast<size_t>(level.cu) +
                                      static_cast<size_t>(i)]);
    return m;
}

namespace {
inline void weights(double t, double w[4], double dw[4]) {
    const double t2 = t * t, t3 = t2 * t;
    w[0] = 0.5 * (-t3 + 2 * t2 - t);
    w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
    w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
    w[3] = 0.5 * (t3 - t2);
    dw[0] = 0.5 * (-3 * t2 + 4 * t - 1);
    dw[1] = 0.5 * (9 * t2 - 10 * t);
    dw[2] = 0.5 * (-9 * t2 + 8 * t + 1);
    dw[3] = 0.5 * (3 * t2 - 2 * t);
}
} // namespace

SurfaceSample HeightField::sample(double u, double v) const {
    const double x = (u - u0_) * inv_, y = (v - v0_) * inv_;
    const double fx = std::floor(x), fy = std::floor(y);
    const double tx = x - fx, ty = y - fy;
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
    double wx[4], dwx[4], wy[4], dwy[4];
    weights(tx, wx, dwx);
    weights(ty, wy, dwy);
    double h = 0, hu = 0, hv = 0;
    const bool inside = ix >= 1 && iy >= 1 && ix + 2 < nu_ && iy + 2 < nv_;
    for (int r = 0; r < 4; ++r) {
        const int jy = inside ? iy - 1 + r : std::clamp(iy - 1 + r, 0, nv_ - 1);
        const float* row = &h_[static_cast<size_t>(jy) * static_cast<size_t>(nu_)];
        double s = 0, ds = 0;
        for (int c = 0; c < 4; ++c) {
            const int jx = inside ? ix - 1 + c : std::clamp(ix - 1 + c, 0, nu_ - 1);
            const double value = row[jx];
            s += wx[c] * value;
            ds += dwx[c] * value;
        }
        h += wy[r] * s;
        hu += wy[r] * ds;
        hv += dwy[r] * s;
    }
    return {h, hu * inv_, hv * inv_};
}

double HeightField::height(double u, double v) const {
    const double x = (u - u0_) * inv_, y = (v - v0_) * inv_;
    const double fx = std::floor(x), fy = std::floor(y);
    const double tx = x - fx, ty = y - fy;
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
    const double tx2 = tx * tx, tx3 = tx2 * tx, ty2 = ty * ty, ty3 = ty2 * ty;
    const double wx[4] = {0.5 * (-tx3 + 2 * tx2 - tx), 0.5 * (3 * tx3 - 5 * tx2 + 2),
                          0.5 * (-3 * tx3 + 4 * tx2 + tx), 0.5 * (tx3 - tx2)};
    const double wy[4] = {0.5 * (-ty3 + 2 * ty2 - ty), 0.5 * (3 * ty3 - 5 * ty2 + 2),
                          0.5 * (-3 * ty3 + 4 * ty2 + ty), 0.5 * (ty3 - ty2)};
    double h = 0;
    if (ix >= 1 && iy >= 1 && ix + 2 < nu_ && iy + 2 < nv_) {
        const float* row = &h_[static_cast<size_t>(iy - 1) * static_cast<size_t>(nu_) +
                               static_cast<size_t>(ix - 1)];
        for (int r = 0; r < 4; ++r, row += nu_)
            h += wy[r] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3]);
        return h;
    }
    for (int r = 0; r < 4; ++r) {
        const int jy = std::clamp(iy - 1 + r, 0, nv_ - 1);
        const float* row = &h_[static_cast<size_t>(jy) * static_cast<size_t>(nu_)];
        double s = 0;
        for (int c = 0; c < 4; ++c)
            s += wx[c] * row[std::clamp(ix - 1 + c, 0, nu_ - 1)];
        h += wy[r] * s;
    }
    return h;
}

cv::Vec3d HeightField::normalOf(const SurfaceSample& s) {
    return cv::normalize(cv::Vec3d(-s.hu, -s.hv, -1.0));
}

cv::Vec3d HeightField::normal(double u, double v) const {
    return normalOf(sample(u, v));
}

bool HeightField::intersect(const cv::Vec3d& o, const cv::Vec3d& d, double tMin, double tMax,
                            double& t, double hint) const {
    if (d[2] <= 1e-9 || h_.empty())
        return false;
    double tTop = (-maxH_ - o[2]) / d[2];
    const double tBottom = (-minH_ - o[2]) / d[2];
    double t1 = std::min(tMax, tBottom);
    if (std::max(tMin, tTop) > t1)
        return false;
    // Tighten the start with the maxima under the ray's path through the slab: blocks first,
    // then cells (twice, the second pass seeing a shorter path).
    for (int pass = 0; pass < 3; ++pass) {
        const double ta = std::max(tMin, tTop);
        const cv::Vec3d pa = o + ta * d, pb = o + t1 * d;
        const double top = levelMax(pass == 0 ? coarse_ : fine_, pa[0], pa[1], pb[0], pb[1]);
        tTop = std::max(tTop, (-top - o[2]) / d[2]);
        if (std::max(tMin, tTop) > t1)
            return false;
    }
    const double t0 = std::max(tMin, tTop);
    double a = t0;
    double ga = g(o, d, a);
    if (ga >= 0) { // the ray starts inside the surface
        t = a;
        return true;
    }
    if (hint > t0 && hint < t1) {
        // Start just before the neighbour's hit; valid only if that point is still in the air
        // (a smooth surface cannot be entered and left again within 2.5 mm of a steep ray).
        const double s = std::max(t0, hint - 2.5);
        const double gs = g(o, d, s);
        if (gs < 0) {
            a = s;
            ga = gs;
        }
    }
    constexpr double kStep = 0.4; // mm along the ray; the narrowest relief is ~1.5 mm wide
    while (a < t1) {
        const double b = std::min(a + kStep, t1);
        const double gb = g(o, d, b);
        if (gb >= 0) {
            // Illinois regula falsi on [a, b], ga < 0 <= gb.
            double lo = a, hi = b, glo = ga, ghi = gb;
            int side = 0;
            double c = b;
            for (int it = 0; it < 60; ++it) {
                c = hi - ghi * (hi - lo) / (ghi - glo);
                const double gc = g(o, d, c);
                if (std::abs(gc) < 1e-12 || hi - lo < 1e-10)
                    break;
                if (gc < 0) {
                    lo = c;
                    glo = gc;
                    if (side == -1)
                        ghi *= 0.5;
                    side = -1;
                } else {
                    hi = c;
                    ghi = gc;
                    if (side == 1)
                        glo *= 0.5;
                    side = 1;
                }
            }
            t = c;
            return true;
        }
        a = b;
        ga = gb;
    }
    return false;
}

cv::Vec2d HeightField::closestUv(const cv::Vec3d& p) const {
    double u = p[0], v = p[1];
    for (int it = 0; it < 30; ++it) {
        const SurfaceSample s = sample(u, v);
        // residual r = S(u,v) - p with S = (u, v, -h); J = [[1,0],[0,1],[-hu,-hv]].
        const double rx = u - p[0], ry = v - p[1], rz = -s.h - p[2];
        const double a11 = 1 + s.hu * s.hu, a12 = s.hu * s.hv, a22 = 1 + s.hv * s.hv;
        const double b1 = -(rx - s.hu * rz), b2 = -(ry - s.hv * rz);
        const double det = a11 * a22 - a12 * a12;
        const double du = (a22 * b1 - a12 * b2) / det;
        const double dv = (a11 * b2 - a12 * b1) / det;
        u += du;
        v += dv;
        if (du * du + dv * dv < 1e-22)
            break;
    }
    return {u, v};
}

} // namespace vl::sim
