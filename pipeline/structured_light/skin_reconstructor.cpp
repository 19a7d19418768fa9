// skin_reconstructor.cpp
#include "pipeline/structured_light/skin_reconstructor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace vl::structured_light {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Matx33f toFloat(const cv::Matx33d& m) {
    cv::Matx33f f;
    for (int i = 0; i < 9; ++i)
        f.val[i] = static_cast<float>(m.val[i]);
    return f;
}
cv::Vec3f toFloat(const cv::Vec3d& v) {
    return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

// The point lambda * (rx, ry, 1) of frame A seen from frame B (X_B = R X_A + t) at normalised
// image coordinates (p, q): least squares over the two image equations
// X_x - p X_z = 0 and X_y - q X_z = 0, each linear in lambda, weighted by wp and wq.
struct DepthFit {
    float lambda = 0;
    float residualP = 0, residualQ = 0; // normalised image errors at the solution
    float gainP = 0, gainQ = 0;         // |d(normalised image coordinate) / d lambda|
    float zB = 0;                       // depth in frame B
};

inline DepthFit fitDepth(const cv::Point2f& ray, const cv::Matx33f& R, const cv::Vec3f& t, float p,
                         float q, float wp, float wq) {
    const cv::Vec3f a = R * cv::Vec3f(ray.x, ray.y, 1.0f);
    const float a1 = a[0] - p * a[2], b1 = t[0] - p * t[2];
    const float a2 = a[1] - q * a[2], b2 = t[1] - q * t[2];
    DepthFit f;
    const float den = wp * a1 * a1 + wq * a2 * a2;
    if (!(den > 0.0f))
        return f;
    f.lambda = -(wp * a1 * b1 + wq * a2 * b2) / den;
    f.zB = f.lambda * a[2] + t[2];
    if (!(f.zB > 0.0f))
        return f;
    f.residualP = (a1 * f.lambda + b1) / f.zB;
    f.residualQ = (a2 * f.lambda + b2) / f.zB;
    f.gainP = std::abs(a1) / f.zB;
    f.gainQ = std::abs(a2) / f.zB;
    return f;
}

} // namespace

SkinReconstructor::SkinReconstructor(const geometry::Rig& rig, const GrayAxis& columns,
                                     const GrayAxis& rows, const ReconstructionParams& params)
    : rig_(rig)
    , columns_(columns)
    , rows_(rows)
    , params_(params)
    , leftRays_(rig.left)
    , rightRays_(rig.right) {
    if (rig_.hasProjector()) {
        projectorRays_ = RayTable(*rig_.projector);
        rLP_ = toFloat(rig_.leftToProjector->R);
        tLP_ = toFloat(rig_.leftToProjector->t);
        const geometry::RigidTransform rightToProj =
            rig_.leftToProjector->after(rig_.leftToRight.inverse());
        rRP_ = toFloat(rightToProj.R);
        tRP_ = toFloat(rightToProj.t);
        projectorFocal_ =
            static_cast<float>(std::sqrt(rig_.projector->fx() * rig_.projector->fy()));
    }
    rLR_ = toFloat(rig_.leftToRight.R);
    tLR_ = toFloat(rig_.leftToRight.t);
    const geometry::RigidTransform rightToLeft = rig_.leftToRight.inverse();
    rRL_ = toFloat(rightToLeft.R);
    tRL_ = toFloat(rightToLeft.t);
    rightFocal_ = static_cast<float>(std::sqrt(rig_.right.fx() * rig_.right.fy()));
    const auto cellCount = static_cast<size_t>(columns_.codes) * static_cast<size_t>(rows_.codes);
    moments_.resize(cellCount);
    leftMaps_.assign(cellCount, CellMap{kNaN, 0, 0, 0, 0, 0, 0, 0});
    rightMaps_ = leftMaps_;
    leftTouched_.reserve(cellCount);
    rightTouched_.reserve(cellCount);
    cellCheck_.assign(cellCount, 0);
    leftCellCount_.resize(cellCount);
}

void SkinReconstructor::fitCells(const DecodedView& view, std::vector<CellMap>& maps,
                                 std::vector<int>& touched) {
    // Only the cells of this view's previous scan need clearing.
    for (const int i : touched) {
        maps[static_cast<size_t>(i)].x0 = kNaN;
        cellCheck_[static_cast<size_t>(i)] = 0;
    }
    touched.clear();
    constexpr uint8_t kPrecise = DecodedView::kUPrecise | DecodedView::kVPrecise;
    for (int y = 0; y < view.u.rows; ++y) {
        const float* u = view.u.ptr<float>(y);
        const float* v = view.v.ptr<float>(y);
        const int32_t* cell = view.cell.ptr<int32_t>(y);
        const uint8_t* flags = view.flags.ptr<uint8_t>(y);
        for (int x = 0; x < view.u.cols; ++x) {
            if (cell[x] < 0 || (flags[x] & kPrecise) != kPrecise)
                continue;
            CellMoments& c = moments_[static_cast<size_t>(cell[x])];
            if (c.n == 0) {
                c.xref = static_cast<float>(x);
                c.yref = static_cast<float>(y);
                c.uref = u[x];
                c.vref = v[x];
                touched.push_back(cell[x]); // within the capacity reserved for every cell
            }
            const float du = u[x] - c.uref, dv = v[x] - c.vref;
            const float px = static_cast<float>(x) - c.xref, py = static_cast<float>(y) - c.yref;
            c.n += 1;
            c.su += du;
            c.sv += dv;
            c.suu += du * du;
            c.suv += du * dv;
            c.svv += dv * dv;
            c.sx += px;
            c.sy += py;
            c.sux += du * px;
            c.svx += dv * px;
            c.suy += du * py;
            c.svy += dv * py;
        }
    }
    const auto minPixels = static_cast<float>(std::max(3, params_.minCellPixels));
    for (const int i : touched) {
        CellMoments& c = moments_[static_cast<size_t>(i)];
        CellMap& m = maps[static_cast<size_t>(i)];
        const CellMoments sums = c;
        c = CellMoments{}; // cleared for the next view
        if (sums.n < minPixels)
            continue;
        // Normal equations M [x0 xu xv]^T = [sx sux svx]^T with M = [n su sv; su suu suv;
        // sv suv svv], solved by Cramer's rule (3x3, well conditioned when the cell's pixels
        // span both directions).
        const double n = sums.n, su = sums.su, sv = sums.sv, suu = sums.suu, suv = sums.suv,
                     svv = sums.svv;
        const double det =
            n * (suu * svv - suv * suv) - su * (su * svv - suv * sv) + sv * (su * suv - suu * sv);
        if (!(std::abs(det) > 1e-6 * n * n * n))
            continue;
        const auto solve = [&](double b0, double b1, double b2, float& k0, float& k1, float& k2) {
            const double d0 = b0 * (suu * svv - suv * suv) - su * (b1 * svv - suv * b2) +
                              sv * (b1 * suv - suu * b2);
            const double d1 =
                n * (b1 * svv - suv * b2) - b0 * (su * svv - suv * sv) + sv * (su * b2 - b1 * sv);
            const double d2 =
                n * (suu * b2 - b1 * suv) - su * (su * b2 - b1 * sv) + b0 * (su * suv - suu * sv);
            k0 = static_cast<float>(d0 / det);
            k1 = static_cast<float>(d1 / det);
            k2 = static_cast<float>(d2 / det);
        };
        solve(sums.sx, sums.sux, sums.svx, m.x0, m.xu, m.xv);
        solve(sums.sy, sums.suy, sums.svy, m.y0, m.yu, m.yv);
        m.x0 += sums.xref;
        m.y0 += sums.yref;
        m.uref = sums.uref;
        m.vref = sums.vref;
    }
}

void SkinReconstructor::stereoPerCell() {
    // One stereo point per cell that both views fitted: the same projector point (the right
    // cell's reference) located in both images through their maps. Its depth is compared with
    // the projector depth of that projector point seen from the same left image position, so
    // the check holds on steep surfaces too.
    const auto maxDiff = static_cast<float>(params_.maxDisagreementMm);
    for (const int i : rightTouched_) {
        const CellMap& r = rightMaps_[static_cast<size_t>(i)];
        const CellMap& l = leftMaps_[static_cast<size_t>(i)];
        if (!(r.x0 == r.x0) || !(l.x0 == l.x0))
            continue;
        const float du = r.uref - l.uref, dv = r.vref - l.vref;
        const float xl = l.x0 + l.xu * du + l.xv * dv, yl = l.y0 + l.yu * du + l.yv * dv;
        cv::Point2f ln, rn, pn;
        if (!leftRays_.interpolate(xl, yl, ln) || !rightRays_.interpolate(r.x0, r.y0, rn) ||
            !projectorRays_.interpolate(r.uref, r.vref, pn))
            continue;
        const DepthFit s = fitDepth(ln, rLR_, tLR_, rn.x, rn.y, 1.0f, 1.0f);
        const DepthFit p = fitDepth(ln, rLP_, tLP_, pn.x, pn.y, 1.0f, 1.0f);
        if (!(s.zB > 0.0f) || !(p.zB > 0.0f))
            continue;
        const float err = std::sqrt(s.residualP * s.residualP + s.residualQ * s.residualQ);
        const bool consistent =
            err * rightFocal_ <= static_cast<float>(params_.maxEpipolarErrorPx) &&
            std::abs(s.lambda - p.lambda) <= maxDiff;
        cellCheck_[static_cast<size_t>(i)] = consistent ? 1 : 2;
    }
}

SkinReconstructor::PathResult
SkinReconstructor::viaProjector(const cv::Point2f& ray, const cv::Matx33f& R, const cv::Vec3f& t,
                                float u, float v, uint8_t flags, ReconstructionStats& stats) const {
    PathResult r;
    cv::Point2f pn;
    if (!projectorRays_.interpolate(u, v, pn))
        return r;
    const bool uPrecise = flags & DecodedView::kUPrecise;
    const bool vPrecise = flags & DecodedView::kVPrecise;
    // A stripe-centre coordinate carries little: weight it down so that the precise one
    // decides, and allow it half a stripe of error.
    const float wu = uPrecise ? 1.0f : 0.01f, wv = vPrecise ? 1.0f : 0.01f;
    const DepthFit f = fitDepth(ray, R, t, pn.x, pn.y, wu, wv);
    if (!(f.zB > 0.0f))
        return r;
    const bool uMajor = f.gainP >= f.gainQ;
    if (params_.requirePrecise && !(uMajor ? uPrecise : vPrecise)) {
        ++stats.rejectedCoarse;
        return r;
    }
    // At the least-squares solution the residual is across the epipolar line; a stripe-centre
    // coordinate may be half a stripe off.
    const float err =
        std::sqrt(f.residualP * f.residualP + f.residualQ * f.residualQ) * projectorFocal_;
    const float halfStripe =
        0.5f * static_cast<float>(uMajor ? rows_.pixelsPerCode : columns_.pixelsPerCode);
    const float allowed = static_cast<float>(params_.maxEpipolarErrorPx) +
                          ((uMajor ? vPrecise : uPrecise) ? 0.0f : halfStripe);
    if (err > allowed) {
        ++stats.rejectedEpipolar;
        return r;
    }
    const float gain = uMajor ? f.gainP : f.gainQ;
    const float sigma = static_cast<float>(params_.projectorNoisePx) / projectorFocal_;
    r.lambda = f.lambda;
    r.information = gain * gain / (sigma * sigma);
    r.ok = true;
    return r;
}

SkinReconstructor::PathResult SkinReconstructor::viaRight(const cv::Point2f& ray, float u, float v,
                                                          int cell,
                                                          ReconstructionStats& stats) const {
    PathResult r;
    const CellMap& c = rightMaps_[static_cast<size_t>(cell)];
    if (!(c.x0 == c.x0))
        return r;
    const float du = u - c.uref, dv = v - c.vref;
    const float xr = c.x0 + c.xu * du + c.xv * dv;
    const float yr = c.y0 + c.yu * du + c.yv * dv;
    cv::Point2f rn;
    if (!rightRays_.interpolate(xr, yr, rn))
        return r;
    const DepthFit f = fitDepth(ray, rLR_, tLR_, rn.x, rn.y, 1.0f, 1.0f);
    if (!(f.zB > 0.0f))
        return r;
    const bool xMajor = f.gainP >= f.gainQ;
    // At the least-squares solution the residual is across the epipolar line.
    const float err =
        std::sqrt(f.residualP * f.residualP + f.residualQ * f.residualQ) * rightFocal_;
    if (err > static_cast<float>(params_.maxEpipolarErrorPx)) {
        ++stats.rejectedEpipolar;
        return r;
    }
    const float gain = xMajor ? f.gainP : f.gainQ;
    const float sigma = static_cast<float>(params_.cameraNoisePx) / rightFocal_;
    r.lambda = f.lambda;
    r.information = gain * gain / (sigma * sigma);
    r.ok = true;
    return r;
}

Status SkinReconstructor::reconstruct(const DecodedView* left, const DecodedView* right,
                                      SkinCloud& out) {
    if (left && left->size() != rig_.left.size)
        return Error::badInput("reconstruction: left view is not the left camera's size");
    if (right && right->size() != rig_.right.size)
        return Error::badInput("reconstruction: right view is not the right camera's size");
    const bool projector = params_.useProjector && rig_.hasProjector();
    const bool stereo = params_.useStereo && left && right;
    if (!projector && !stereo)
        return Error::badInput("reconstruction: needs the projector calibration or both views");
    // Without the projector the stereo depth is the result, so it is needed at every pixel.
    const bool perPixelStereo = stereo && (params_.stereoPerPixel || !projector);

    out.points.clear();
    out.stats = {};
    ReconstructionStats& stats = out.stats;
    out.leftDepth.create(rig_.left.size, CV_32FC1);
    out.leftDepth.setTo(kNaN);
    if (stereo) {
        fitCells(*right, rightMaps_, rightTouched_);
        if (!perPixelStereo) {
            fitCells(*left, leftMaps_, leftTouched_);
            if (projector)
                stereoPerCell();
            for (const int i : rightTouched_)
                stats.stereoCells += cellCheck_[static_cast<size_t>(i)] != 0;
        }
    }
    std::fill(leftCellCount_.begin(), leftCellCount_.end(), uint16_t{0});

    const auto minZ = static_cast<float>(params_.minDepthMm);
    const auto maxZ = static_cast<float>(params_.maxDepthMm);
    const auto maxDiff = static_cast<float>(params_.maxDisagreementMm);
    constexpr uint8_t kAnyPrecise = DecodedView::kUPrecise | DecodedView::kVPrecise;
    if (left) {
        for (int y = 0; y < left->u.rows; ++y) {
            const float* u = left->u.ptr<float>(y);
            const float* v = left->v.ptr<float>(y);
            const int32_t* cell = left->cell.ptr<int32_t>(y);
            const uint8_t* flags = left->flags.ptr<uint8_t>(y);
            float* depth = out.leftDepth.ptr<float>(y);
            for (int x = 0; x < left->u.cols; ++x) {
                if (cell[x] < 0)
                    continue;
                ++stats.leftDecoded;
                const auto ci = static_cast<size_t>(cell[x]);
                leftCellCount_[ci] = static_cast<uint16_t>(std::min(65535, leftCellCount_[ci] + 1));
                const cv::Point2f ray = leftRays_.at(x, y);
                PathResult p, s;
                if (projector)
                    p = viaProjector(ray, rLP_, tLP_, u[x], v[x], flags[x], stats);
                if (perPixelStereo && (!params_.requirePrecise || (flags[x] & kAnyPrecise)))
                    s = viaRight(ray, u[x], v[x], cell[x], stats);
                float z;
                if (p.ok && s.ok) {
                    if (std::abs(p.lambda - s.lambda) > maxDiff) {
                        ++stats.rejectedDisagreement;
                        continue;
                    }
                    z = (p.information * p.lambda + s.information * s.lambda) /
                        (p.information + s.information);
                    ++stats.stereoFused;
                } else if (p.ok) {
                    z = p.lambda;
                    if (cellCheck_[ci] == 2) {
                        ++stats.rejectedDisagreement;
                        continue;
                    }
                    stats.stereoChecked += cellCheck_[ci] == 1;
                } else if (s.ok) {
                    z = s.lambda;
                } else {
                    continue;
                }
                if (z >= minZ && z <= maxZ)
                    depth[x] = z;
            }
        }
        stats.rejectedIsolated += filterIsolated(out.leftDepth, rig_.left.fx());
        for (int y = 0; y < out.leftDepth.rows; ++y) {
            const float* depth = out.leftDepth.ptr<float>(y);
            for (int x = 0; x < out.leftDepth.cols; ++x) {
                if (!(depth[x] == depth[x]))
                    continue;
                const cv::Point2f ray = leftRays_.at(x, y);
                out.points.emplace_back(ray.x * depth[x], ray.y * depth[x], depth[x]);
            }
        }
        stats.leftPoints = static_cast<int>(out.points.size());
    }
    if (right && projector && (params_.addRightOnly || !left))
        addRightOnly(*right, out);
    return {};
}

void SkinReconstructor::addRightOnly(const DecodedView& right, SkinCloud& out) {
    rightDepth_.create(rig_.right.size, CV_32FC1);
    rightDepth_.setTo(kNaN);
    ReconstructionStats& stats = out.stats;
    const auto minZ = static_cast<float>(params_.minDepthMm);
    const auto maxZ = static_cast<float>(params_.maxDepthMm);
    for (int y = 0; y < right.u.rows; ++y) {
        const float* u = right.u.ptr<float>(y);
        const float* v = right.v.ptr<float>(y);
        const int32_t* cell = right.cell.ptr<int32_t>(y);
        const uint8_t* flags = right.flags.ptr<uint8_t>(y);
        float* depth = rightDepth_.ptr<float>(y);
        for (int x = 0; x < right.u.cols; ++x) {
            if (cell[x] < 0 || leftCellCount_[static_cast<size_t>(cell[x])] != 0)
                continue;
            const PathResult p =
                viaProjector(rightRays_.at(x, y), rRP_, tRP_, u[x], v[x], flags[x], stats);
            if (!p.ok)
                continue;
            // Depth range on the left camera's z.
            const cv::Point2f ray = rightRays_.at(x, y);
            const cv::Vec3f X =
                rRL_ * cv::Vec3f(ray.x * p.lambda, ray.y * p.lambda, p.lambda) + tRL_;
            if (X[2] >= minZ && X[2] <= maxZ)
                depth[x] = p.lambda;
        }
    }
    stats.rejectedIsolated += filterIsolated(rightDepth_, rig_.right.fx());
    for (int y = 0; y < rightDepth_.rows; ++y) {
        const float* depth = rightDepth_.ptr<float>(y);
        for (int x = 0; x < rightDepth_.cols; ++x) {
            if (!(depth[x] == depth[x]))
                continue;
            const cv::Point2f ray = rightRays_.at(x, y);
            const cv::Vec3f X =
                rRL_ * cv::Vec3f(ray.x * depth[x], ray.y * depth[x], depth[x]) + tRL_;
            out.points.emplace_back(X[0], X[1], X[2]);
            ++stats.rightOnlyPoints;
        }
    }
}

int SkinReconstructor::filterIsolated(cv::Mat& depth, double focalPx) const {
    // A point none of whose neighbours lies near it is a decoding error that survived the
    // checks (or a lone pixel on a silhouette): drop it. Decided on the unfiltered map, applied
    // after, so that the result does not depend on the scan order.
    if (params_.minAgreeingNeighbours <= 0)
        return 0;
    const auto tol = static_cast<float>(params_.neighbourToleranceMm);
    // Between neighbouring pixels at depth z a surface of slope s steps by up to z tan(s) / f.
    const auto slope = static_cast<float>(
        std::tan(std::clamp(params_.maxSlopeDeg, 0.0, 89.0) * 3.14159265358979 / 180) / focalPx);
    const int w = depth.cols, h = depth.rows;
    int removed = 0;
    // Mark with a negative value; restore below.
    for (int y = 0; y < h; ++y) {
        float* row = depth.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            const float z = row[x];
            if (!(z == z))
                continue;
            int agree = 0;
            for (int dy = -1; dy <= 1; ++dy) {
                const int yy = y + dy;
                if (yy < 0 || yy >= h)
                    continue;
                const float* r = depth.ptr<float>(yy);
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = x + dx;
                    if ((dx == 0 && dy == 0) || xx < 0 || xx >= w)
                        continue;
                    const float n = std::abs(r[xx]); // marked points still count as they were
                    agree += std::abs(n - z) <= tol + slope * z ? 1 : 0;
                }
            }
            if (agree < params_.minAgreeingNeighbours) {
                row[x] = -z;
                ++removed;
            }
        }
    }
    for (int y = 0; y < h; ++y) {
        float* row = depth.ptr<float>(y);
        for (int x = 0; x < w; ++x)
            if (row[x] < 0)
                row[x] = kNaN;
    }
    return removed;
}

} // namespace vl::structured_light
