// vein_fitter.cpp - see vein_fitter.h.
#include "pipeline/stereo/vein_fitter.h"

#include <algorithm>
#include <cmath>

namespace vl::stereo {

VeinFitter::VeinFitter(const StereoGeometry& geometry, const FitParams& params)
    : geometry_(&geometry)
    , params_(params) {
    for (auto* v : {&t_, &w_, &base_, &res_, &scratch_, &rt_, &rv_, &rw_})
        v->reserve(4096);
    xyz_.reserve(3 * 4096);
}

double VeinFitter::robustSigma(std::span<const double> residuals, size_t count) {
    scratch_.clear();
    for (size_t i = 0; i < count; ++i)
        if (residuals[i] >= 0)
            scratch_.push_back(residuals[i]);
    if (scratch_.empty())
        return 0;
    const auto mid = scratch_.begin() + static_cast<long>(scratch_.size() / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.end());
    return 1.4826 * *mid;
}

bool VeinFitter::fit(std::span<const PointMatch> matches, std::span<const cv::Vec3d> points,
                     std::span<const uint8_t> valid, VeinSet& out, std::span<cv::Vec3d> fitted,
                     std::span<uint8_t> inlier) {
    const FitParams& p = params_;
    const size_t n = matches.size();
    if (n < 4 || points.size() < n || valid.size() < n || fitted.size() < n || inlier.size() < n)
        return false;
    t_.resize(n);
    xyz_.resize(3 * n);
    w_.resize(n);
    base_.resize(n);
    res_.resize(n);
    double zsum = 0;
    int zcount = 0;
    for (size_t i = 0; i < n; ++i) {
        t_[i] = matches[i].leftArc;
        for (int d = 0; d < 3; ++d)
            xyz_[3 * i + static_cast<size_t>(d)] = points[i][d];
        // A crossing's disparity is as uncertain as 1 / tan of the vein's angle to its epipolar
        // line: measured points count by that (full weight from 30 degrees); bridged ones
        // carry less information than measured ones.
        const double c = std::min(1.0, matches[i].conditioning / 0.5);
        base_[i] = valid[i] ? (matches[i].measured ? std::max(0.1, c * c) : 0.3) : 0.0;
        w_[i] = base_[i];
        if (valid[i]) {
            zsum += points[i][2];
            ++zcount;
        }
        inlier[i] = 0;
    }
    if (zcount < 4)
        return false;
    const double pxPerMm = geometry_->focal() / (zsum / zcount);
    const double t0 = t_.front(), t1 = t_.back();
    if (!(t1 > t0) || (t1 - t0) / pxPerMm < p.minVeinMm)
        return false;
    const int spans =
        std::max(1, static_cast<int>(std::lround((t1 - t0) / (p.segmentMm * pxPerMm))));

    // Robust fit: refit without the points beyond the cut.
    for (int it = 0; it <= std::max(0, p.robustIterations); ++it) {
        if (!curve_.fit(t_, xyz_, 3, w_, t0, t1, spans, p.smoothness))
            return false;
        for (size_t i = 0; i < n; ++i) {
            double c[3];
            curve_.evaluate(t_[i], c);
            res_[i] = base_[i] > 0 ? std::sqrt((c[0] - xyz_[3 * i]) * (c[0] - xyz_[3 * i]) +
                                               (c[1] - xyz_[3 * i + 1]) * (c[1] - xyz_[3 * i + 1]) +
                                               (c[2] - xyz_[3 * i + 2]) * (c[2] - xyz_[3 * i + 2]))
                                   : -1.0;
        }
        if (it == p.robustIterations)
            break;
        const double cut = std::max(p.minOutlierMm, p.outlierSigmas * robustSigma(res_, n));
        int kept = 0;
        for (size_t i = 0; i < n; ++i) {
            w_[i] = base_[i] > 0 && res_[i] <= cut ? base_[i] : 0.0;
            kept += w_[i] > 0;
        }
        if (kept < 4)
            return false;
    }
    // The vein spans its inliers, not the rejected ends.
    size_t ia = n, ib = 0;
    for (size_t i = 0; i < n; ++i) {
        double c[3];
        curve_.evaluate(t_[i], c);
        fitted[i] = {c[0], c[1], c[2]};
        inlier[i] = w_[i] > 0;
        if (inlier[i]) {
            ia = std::min(ia, i);
            ib = std::max(ib, i);
        }
    }
    if (ia >= ib)
        return false;
    const double ta = t_[ia], tb = t_[ib];
    if ((tb - ta) / pxPerMm < p.minVeinMm)
        return false;

    // Radius from the widths of both views at the fitted points, where they were measured.
    const geometry::Rig& rig = geometry_->rig();
    rt_.clear();
    rv_.clear();
    rw_.clear();
    for (size_t i = ia; i <= ib; ++i) {
        if (!inlier[i])
            continue;
        const PointMatch& m = matches[i];
        const cv::Vec3d& X = fitted[i];
        double sum = 0;
        int views = 0;
        if (m.leftWidth > 0 && X[2] > 0) {
            sum += m.leftWidth * X[2] / rig.left.fx();
            ++views;
        }
        const cv::Vec3d Xr = rig.leftToRight.apply(X);
        if (m.measured && m.rightWidth > 0 && Xr[2] > 0) {
            sum += m.rightWidth * Xr[2] / rig.right.fx();
            ++views;
        }
        if (views == 0)
            continue;
        rt_.push_back(t_[i]);
        rv_.push_back(0.5 * p.widthScale * sum / views);
        rw_.push_back(views);
    }
    bool haveRadius = false;
    double constantRadius = 0;
    if (rt_.size() >= 4) {
        const int rspans =
            std::max(1, static_cast<int>(std::lround((tb - ta) / (p.radiusSegmentMm * pxPerMm))));
        haveRadius = radius_.fit(rt_, rv_, 1, rw_, ta, tb, rspans, 4 * p.smoothness);
    }
    if (!haveRadius && !rv_.empty()) {
        scratch_.assign(rv_.begin(), rv_.end());
        const auto mid = scratch_.begin() + static_cast<long>(scratch_.size() / 2);
        std::nth_element(scratch_.begin(), mid, scratch_.end());
        constantRadius = *mid;
    }

    // Samples every sampleMm of 3D arc length, marching the curve in small parameter steps.
    VeinCurve vein;
    vein.first = static_cast<uint32_t>(out.samples.size());
    const double dt = std::max(1e-3, 0.1 * p.sampleMm * pxPerMm);
    double length = 0, nextAt = 0;
    double prev[3];
    curve_.evaluate(ta, prev);
    const auto emit = [&](double t) {
        double c[3], g[3];
        curve_.evaluate(t, c, g);
        VeinSample s;
        s.position =
            cv::Vec3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
        const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        s.tangent = gn > 1e-12
                        ? cv::Vec3f(static_cast<float>(g[0] / gn), static_cast<float>(g[1] / gn),
                                    static_cast<float>(g[2] / gn))
                        : cv::Vec3f(1, 0, 0);
        double r = constantRadius;
        if (haveRadius)
            radius_.evaluate(t, &r);
        s.radiusMm = static_cast<float>(std::max(0.05, r));
        out.samples.push_back(s);
    };
    for (double t = ta;; t = std::min(tb, t + dt)) {
        double c[3];
        curve_.evaluate(t, c);
        length +=
            std::sqrt((c[0] - prev[0]) * (c[0] - prev[0]) + (c[1] - prev[1]) * (c[1] - prev[1]) +
                      (c[2] - prev[2]) * (c[2] - prev[2]));
        std::copy(c, c + 3, prev);
        if (length >= nextAt || t >= tb) {
            emit(t);
            nextAt = length + p.sampleMm;
        }
        if (t >= tb)
            break;
    }
    vein.count = static_cast<uint32_t>(out.samples.size()) - vein.first;
    vein.lengthMm = static_cast<float>(length);
    if (vein.count < 2) {
        out.samples.resize(vein.first);
        return false;
    }
    out.veins.push_back(vein);
    return true;
}

} // namespace vl::stereo
