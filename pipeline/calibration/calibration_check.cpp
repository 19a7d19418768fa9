// calibration_check.cpp
#include "pipeline/calibration/calibration_check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include <opencv2/calib3d.hpp>

#include "pipeline/calibration/epipolar_error.h"

namespace vl::calibration {

using structured_light::DecodedView;

namespace {

// Normal equations of one bucket's affine fit x = a du + b dv + c (and y likewise).
struct Bucket {
    std::array<double, 6> m{}; // sum du^2, du dv, dv^2, du, dv, n
    std::array<double, 3> bx{}, by{};
    void add(double du, double dv, double x, double y) {
        m[0] += du * du;
        m[1] += du * dv;
        m[2] += dv * dv;
        m[3] += du;
        m[4] += dv;
        m[5] += 1;
        bx[0] += x * du;
        bx[1] += x * dv;
        bx[2] += x;
        by[0] += y * du;
        by[1] += y * dv;
        by[2] += y;
    }
    // Solves both fits; false when singular.
    bool solve(cv::Vec3d& fx, cv::Vec3d& fy) const {
        const cv::Matx33d A(m[0], m[1], m[3], m[1], m[2], m[4], m[3], m[4], m[5]);
        if (std::abs(cv::determinant(A)) < 1e-9)
            return false;
        const cv::Matx33d Ai = A.inv();
        fx = Ai * cv::Vec3d(bx[0], bx[1], bx[2]);
        fy = Ai * cv::Vec3d(by[0], by[1], by[2]);
        return true;
    }
};

std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

const char* statisticName(CheckStatistic s) {
    return s == CheckStatistic::Median ? "median" : "rms";
}

// Linear triangulation from normalised coordinates of two views, a -> b pose.
cv::Vec3d triangulate(const cv::Point2d& na, const cv::Point2d& nb,
                      const geometry::RigidTransform& aToB) {
    // Midpoint of the common perpendicular of the two rays (in frame a).
    const cv::Vec3d da = cv::normalize(cv::Vec3d(na.x, na.y, 1.0));
    const cv::Vec3d cb = aToB.centre();
    const cv::Vec3d db = cv::normalize(aToB.R.t() * cv::Vec3d(nb.x, nb.y, 1.0));
    const cv::Vec3d w = -cb; // origin a (0) - origin b
    const double a = da.dot(da), b = da.dot(db), c = db.dot(db), d = da.dot(w), e = db.dot(w);
    const double den = a * c - b * b;
    if (std::abs(den) < 1e-12)
        return {0, 0, -1};
    const double s = (b * e - c * d) / den, t = (a * e - b * d) / den;
    return 0.5 * (s * da + (cb + t * db));
}

struct Plane {
    cv::Vec3d n;
    double d = 0; // n . x + d = 0
};

std::optional<Plane> fitPlane(const std::vector<cv::Vec3d>& pts) {
    if (pts.size() < 3)
        return std::nullopt;
    cv::Vec3d mean(0, 0, 0);
    for (const auto& p : pts)
        mean += p;
    mean /= static_cast<double>(pts.size());
    cv::Matx33d C = cv::Matx33d::zeros();
    for (const auto& p : pts) {
        const cv::Vec3d q = p - mean;
        C += q * q.t();
    }
    cv::Mat eval, evec;
    cv::eigen(cv::Mat(C), eval, evec);
    const cv::Vec3d n(evec.at<double>(2, 0), evec.at<double>(2, 1), evec.at<double>(2, 2));
    return Plane{n, -n.dot(mean)};
}

// RANSAC then least squares on the inliers; returns the plane and the inlier share.
std::pair<std::optional<Plane>, double> robustPlane(const std::vector<cv::Vec3d>& pts,
                                                    double inlierMm) {
    if (pts.size() < 10)
        return {std::nullopt, 0.0};
    std::mt19937 rng(12345); // deterministic: the same scan gives the same verdict
    std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
    size_t best = 0;
    Plane bestPlane;
    for (int it = 0; it < 300; ++it) {
        const cv::Vec3d a = pts[pick(rng)], b = pts[pick(rng)], c = pts[pick(rng)];
        cv::Vec3d n = (b - a).cross(c - a);
        const double len = cv::norm(n);
        if (len < 1e-9)
            continue;
        n /= len;
        const double d = -n.dot(a);
        size_t count = 0;
        for (const auto& p : pts)
            count += std::abs(n.dot(p) + d) <= inlierMm ? 1 : 0;
        if (count > best) {
            best = count;
            bestPlane = {n, d};
        }
    }
    if (best < 3)
        return {std::nullopt, 0.0};
    std::vector<cv::Vec3d> inliers;
    for (const auto& p : pts)
        if (std::abs(bestPlane.n.dot(p) + bestPlane.d) <= inlierMm)
            inliers.push_back(p);
    auto plane = fitPlane(inliers);
    if (!plane)
        return {std::nullopt, 0.0};
    size_t count = 0;
    for (const auto& p : pts)
        count += std::abs(plane->n.dot(p) + plane->d) <= inlierMm ? 1 : 0;
    return {plane, static_cast<double>(count) / static_cast<double>(pts.size())};
}

} // namespace

std::vector<std::optional<cv::Point2f>> locateProjectorGrid(const DecodedView& view,
                                                            cv::Size projectorSize,
                                                            const CalibrationCheckParams& params,
                                                            std::vector<cv::Point2f>& gridPoints) {
    const int step = std::max(1, params.gridStepPx);
    const int nx = (projectorSize.width - 1) / step + 1, ny = (projectorSize.height - 1) / step + 1;
    gridPoints.clear();
    for (int l = 0; l < ny; ++l)
        for (int k = 0; k < nx; ++k)
            gridPoints.emplace_back(static_cast<float>(k * step), static_cast<float>(l * step));
    std::vector<std::optional<cv::Point2f>> out(gridPoints.size());
    if (view.empty())
        return out;
    const int stride = std::max(1, params.pixelStride);
    // Sub-stripe precise pixels only, unless the scan has few of them.
    int decoded = 0, precise = 0;
    const uint8_t bothPrecise = DecodedView::kUPrecise | DecodedView::kVPrecise;
    for (int y = 0; y < view.u.rows; y += stride) {
        const uint8_t* f = view.flags.ptr<uint8_t>(y);
        for (int x = 0; x < view.u.cols; x += stride) {
            decoded += (f[x] & DecodedView::kDecoded) ? 1 : 0;
            precise += (f[x] & DecodedView::kDecoded) && (f[x] & bothPrecise) == bothPrecise;
        }
    }
    const bool preciseOnly = precise * 2 > decoded;
    const auto sampleAt = [&](int x, int y, int& index, double& du, double& dv) {
        const uint8_t f = view.flags.at<uint8_t>(y, x);
        if (!(f & DecodedView::kDecoded) || (preciseOnly && (f & bothPrecise) != bothPrecise))
            return false;
        const float u = view.u.at<float>(y, x), v = view.v.at<float>(y, x);
        if (!std::isfinite(u) || !std::isfinite(v))
            return false;
        const int k = static_cast<int>(std::lround(u / step)),
                  l = static_cast<int>(std::lround(v / step));
        if (k < 0 || k >= nx || l < 0 || l >= ny)
            return false;
        index = l * nx + k;
        du = u - k * step;
        dv = v - l * step;
        return true;
    };
    std::vector<cv::Vec3d> fx(gridPoints.size()), fy(gridPoints.size());
    std::vector<uint8_t> ok(gridPoints.size(), 0);
    for (int pass = 0; pass < 2; ++pass) {
        std::vector<Bucket> buckets(gridPoints.size());
        for (int y = 0; y < view.u.rows; y += stride)
            for (int x = 0; x < view.u.cols; x += stride) {
                int i = 0;
                double du = 0, dv = 0;
                if (!sampleAt(x, y, i, du, dv))
                    continue;
                if (pass == 1) {
                    if (!ok[static_cast<size_t>(i)])
                        continue;
                    const cv::Vec3d& a = fx[static_cast<size_t>(i)];
                    const cv::Vec3d& b = fy[static_cast<size_t>(i)];
                    if (std::hypot(a[0] * du + a[1] * dv + a[2] - x,
                                   b[0] * du + b[1] * dv + b[2] - y) > params.fitOutlierPx)
                        continue;
                }
                buckets[static_cast<size_t>(i)].add(du, dv, x, y);
            }
        for (size_t i = 0; i < buckets.size(); ++i)
            ok[i] = buckets[i].m[5] >= params.minSamples && buckets[i].solve(fx[i], fy[i]);
    }
    for (size_t i = 0; i < out.size(); ++i)
        if (ok[i])
            out[i] = cv::Point2f(static_cast<float>(fx[i][2]), static_cast<float>(fy[i][2]));
    return out;
}

Expected<CalibrationCheck> checkCalibration(const geometry::Rig& rig, const DecodedView& left,
                                            const DecodedView& right,
                                            const CalibrationCheckParams& params) {
    if (!rig.hasProjector())
        return Error::badInput("the calibration has no projector nodes (proj_K, proj_dist, "
                               "proj_R, proj_T): calibrate the projector first");
    if (left.empty())
        return Error::badInput("no left Gray-code scan to check against");
    const geometry::CameraModel& P = *rig.projector;
    std::vector<cv::Point2f> grid;
    const auto inLeft = locateProjectorGrid(left, P.size, params, grid);
    std::vector<cv::Point2f> gridR;
    const auto inRight = locateProjectorGrid(right, P.size, params, gridR);

    CalibrationCheck out;
    out.gridPoints = static_cast<int>(grid.size());
    std::vector<cv::Point2f> lp, pp, ls, rs, ps; // left/projector pairs; stereo triples
    for (size_t i = 0; i < grid.size(); ++i) {
        if (!inLeft[i])
            continue;
        lp.push_back(*inLeft[i]);
        pp.push_back(grid[i]);
        if (inRight[i]) {
            ls.push_back(*inLeft[i]);
            rs.push_back(*inRight[i]);
            ps.push_back(grid[i]);
        }
    }
    out.leftMatches = static_cast<int>(lp.size());
    out.stereoMatches = static_cast<int>(ls.size());
    if (out.leftMatches < 50)
        return Error::badInput("only " + std::to_string(out.leftMatches) +
                               " projector points decoded in the left view (at least 50 "
                               "needed): is the projector lighting the scene?");

    const auto addMeasure = [&](CheckMeasureKind kind, const std::vector<double>& e, double limit) {
        const CheckMeasure m{kind, ErrorStats::of(e), limit, params.statistic};
        if (!m.holds())
            out.reasons.push_back(std::string(m.name()) + ": " + statisticName(m.statistic) + " " +
                                  fixed(m.value(), 3) + " " + m.unit() + " > " + fixed(m.limit, 3) +
                                  " " + m.unit());
        out.measures.push_back(m);
    };

    // Points in 3D: from the two cameras where the right view has them, else left + projector.
    std::vector<cv::Vec3d> points;
    const bool stereo = out.stereoMatches >= 50;
    if (stereo) {
        addMeasure(CheckMeasureKind::EpipolarLeftRight,
                   epipolarDistances(rig.left, rig.right, rig.leftToRight, ls, rs),
                   params.maxEpipolarPx);
        std::vector<cv::Point2f> nl, nr;
        rig.left.undistort(ls, nl);
        rig.right.undistort(rs, nr);
        std::vector<double> reprojection;
        for (size_t i = 0; i < nl.size(); ++i) {
            const cv::Vec3d X = triangulate(nl[i], nr[i], rig.leftToRight);
            if (X[2] <= 0)
                continue;
            points.push_back(X);
            const cv::Point2d q = P.project(rig.leftToProjector->apply(X));
            reprojection.push_back(std::hypot(q.x - ps[i].x, q.y - ps[i].y));
        }
        addMeasure(CheckMeasureKind::ProjectorReprojection, reprojection,
                   params.maxProjectorReprojectionPx);
    }
    addMeasure(CheckMeasureKind::EpipolarLeftProjector,
               epipolarDistances(rig.left, P, *rig.leftToProjector, lp, pp),
               params.maxProjectorEpipolarPx);
    if (!stereo) {
        std::vector<cv::Point2f> nl, np;
        rig.left.undistort(lp, nl);
        P.undistort(pp, np);
        for (size_t i = 0; i < nl.size(); ++i) {
            const cv::Vec3d X = triangulate(nl[i], np[i], *rig.leftToProjector);
            if (X[2] > 0)
                points.push_back(X);
        }
    }
    const auto [plane, share] = robustPlane(points, params.planeInlierMm);
    out.planeShare = share;
    out.sceneIsPlane = plane && share >= params.minPlaneShare;
    if (out.sceneIsPlane) {
        std::vector<double> d;
        for (const auto& p : points) {
            const double dist = std::abs(plane->n.dot(p) + plane->d);
            if (dist <= params.planeInlierMm)
                d.push_back(dist);
        }
        addMeasure(CheckMeasureKind::PlaneFlatness, d, params.maxPlaneRmsMm);
    }
    out.holds = out.reasons.empty();
    return out;
}

CalibrationCheckParams perScanCheckParams(double maxEpipolarPx, double maxProjectorPx) {
    CalibrationCheckParams p;
    p.statistic = CheckStatistic::Median;
    p.gridStepPx = 16;
    p.pixelStride = 2;
    p.maxEpipolarPx = maxEpipolarPx;
    p.maxProjectorEpipolarPx = maxProjectorPx;
    p.maxProjectorReprojectionPx = maxProjectorPx;
    return p;
}

std::string CalibrationCheck::reasonsLine() const {
    std::string line;
    for (const std::string& r : reasons)
        line += (line.empty() ? "" : "; ") + r;
    return line;
}

const char* measureName(CheckMeasureKind kind) {
    switch (kind) {
    case CheckMeasureKind::EpipolarLeftRight:
        return "epipolar left-right";
    case CheckMeasureKind::EpipolarLeftProjector:
        return "epipolar left-projector";
    case CheckMeasureKind::ProjectorReprojection:
        return "projector reprojection of the stereo points";
    case CheckMeasureKind::PlaneFlatness:
        return "flatness of the scanned plane";
    }
    return "?";
}

const char* measureUnit(CheckMeasureKind kind) {
    return kind == CheckMeasureKind::PlaneFlatness ? "mm" : "px";
}

std::string CalibrationCheck::summary() const {
    std::string line;
    for (const CheckMeasure& m : measures)
        line += (line.empty() ? "" : ", ") + std::string(m.name()) + " " +
                statisticName(m.statistic) + " " + fixed(m.value(), 3) + " " + m.unit() +
                " (limit " + fixed(m.limit, 3) + ")";
    return line;
}

} // namespace vl::calibration
