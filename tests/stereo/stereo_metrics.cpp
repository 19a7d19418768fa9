// stereo_metrics.cpp - see stereo_metrics.h.
#include "tests/stereo/stereo_metrics.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "pipeline/stereo/triangulator.h"

namespace vl::stereo_test {

double quantile(std::vector<double> v, double q) {
    if (v.empty())
        return 0;
    const auto it = v.begin() + static_cast<long>(std::clamp(q, 0.0, 1.0) * (v.size() - 1));
    std::nth_element(v.begin(), it, v.end());
    return *it;
}

TruthIndex::TruthIndex(std::vector<sim::TrueVein> veins, const sim::ViewCentrelines& left,
                       const sim::ViewCentrelines& right)
    : veins_(std::move(veins)) {
    both_.resize(veins_.size());
    any_.resize(veins_.size());
    for (size_t v = 0; v < veins_.size(); ++v) {
        const size_t n = veins_[v].points.size();
        both_[v].assign(n, 0);
        any_[v].assign(n, 0);
        for (size_t k = 0; k < n; ++k) {
            const bool l = v < left.size() && k < left[v].size() && left[v][k].has_value();
            const bool r = v < right.size() && k < right[v].size() && right[v][k].has_value();
            both_[v][k] = l && r;
            any_[v][k] = l || r;
        }
    }
}

TruthIndex::Nearest TruthIndex::nearest(const cv::Vec3d& p) const {
    Nearest best;
    for (size_t v = 0; v < veins_.size(); ++v) {
        const auto& pts = veins_[v].points;
        for (size_t k = 0; k + 1 < pts.size(); ++k) {
            const cv::Vec3d a = pts[k], ab = pts[k + 1] - pts[k];
            const double l2 = ab.dot(ab);
            const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
            const double d = cv::norm(p - (a + t * ab));
            if (d < best.distance)
                best = {d, static_cast<int>(v), static_cast<int>(k), t};
        }
    }
    return best;
}

cv::Vec3d TruthIndex::pointAt(const Nearest& n) const {
    const auto& p = veins_[static_cast<size_t>(n.vein)].points;
    return p[static_cast<size_t>(n.index)] * (1 - n.t) + p[static_cast<size_t>(n.index) + 1] * n.t;
}

bool coveredBy(const stereo::VeinSet& veins, const cv::Vec3d& p, double mm) {
    for (const auto& s : veins.samples)
        if (cv::norm(cv::Vec3d(s.position) - p) <= mm)
            return true;
    return false;
}

double nearestPx(cv::Point2d p, const segmentation::CenterlineGraph& g) {
    double best = 1e9;
    for (const auto& q : g.points)
        best = std::min(best, std::hypot(q.position.x - p.x, q.position.y - p.y));
    return best;
}

double TruthIndex::radiusAt(const Nearest& n) const {
    const auto& r = veins_[static_cast<size_t>(n.vein)].radiusMm;
    return r[static_cast<size_t>(n.index)] * (1 - n.t) + r[static_cast<size_t>(n.index) + 1] * n.t;
}

double TruthIndex::depthAt(const Nearest& n) const {
    const auto& d = veins_[static_cast<size_t>(n.vein)].depthMm;
    return d[static_cast<size_t>(n.index)] * (1 - n.t) + d[static_cast<size_t>(n.index) + 1] * n.t;
}

AccuracyFigures evaluate(const TruthIndex& truth, const stereo::VeinSet& veins,
                         const stereo::VeinReconstructor* recon) {
    AccuracyFigures f;
    std::vector<double> dist, radiusErr, radiusSigned, depthErr, depthSigned;
    for (const auto& s : veins.samples) {
        const auto n = truth.nearest(cv::Vec3d(s.position));
        dist.push_back(n.distance);
        if (n.distance > 1.0)
            continue;
        const double dr = s.radiusMm - truth.radiusAt(n);
        radiusErr.push_back(std::abs(dr));
        radiusSigned.push_back(dr);
        if (veins.hasDepth && s.depthMm == s.depthMm) {
            const double dd = s.depthMm - truth.depthAt(n);
            depthErr.push_back(std::abs(dd));
            depthSigned.push_back(dd);
        }
    }
    f.samples = static_cast<int>(dist.size());
    f.medianMm = quantile(dist, 0.5);
    f.p95Mm = quantile(dist, 0.95);
    f.within1mm = dist.empty() ? 0
                               : static_cast<double>(std::count_if(
                                     dist.begin(), dist.end(), [](double d) { return d <= 1.0; })) /
                                     dist.size();
    f.radiusMedianErrMm = quantile(radiusErr, 0.5);
    f.radiusBiasMm = quantile(radiusSigned, 0.5);
    f.depthSamples = static_cast<int>(depthErr.size());
    f.depthMedianErrMm = quantile(depthErr, 0.5);
    f.depthBiasMm = quantile(depthSigned, 0.5);

    // Completeness: true points (visible) with a reconstructed sample within 1 mm.
    int both = 0, bothHit = 0, any = 0, anyHit = 0;
    for (size_t v = 0; v < truth.veins().size(); ++v) {
        const auto& pts = truth.veins()[v].points;
        for (size_t k = 0; k < pts.size(); ++k) {
            const bool b = truth.visibleInBoth(static_cast<int>(v), static_cast<int>(k));
            const bool a = truth.visibleInAny(static_cast<int>(v), static_cast<int>(k));
            if (!a)
                continue;
            const bool hit = coveredBy(veins, pts[k]);
            ++any;
            anyHit += hit;
            if (b) {
                ++both;
                bothHit += hit;
            }
        }
    }
    f.visibleBoth = both;
    f.completeness = both ? static_cast<double>(bothHit) / both : 0;
    f.completenessAny = any ? static_cast<double>(anyHit) / any : 0;

    if (recon) {
        // Back-projection error (the paper's Fig. 15): each measured match's 2D points against
        // the reprojection of its 3D vein (the polyline of its samples) in each view.
        const stereo::Triangulator tri(recon->geometry());
        const auto& matches = recon->matches().matches;
        const auto inl = recon->inliers();
        const auto veinOf = recon->veinOfMatch();
        std::vector<std::vector<cv::Point2d>> projL(veins.veins.size()), projR(veins.veins.size());
        for (size_t v = 0; v < veins.veins.size(); ++v)
            for (const auto& s : veins.samplesOf(veins.veins[v])) {
                projL[v].push_back(tri.project(stereo::Side::Left, cv::Vec3d(s.position)));
                projR[v].push_back(tri.project(stereo::Side::Right, cv::Vec3d(s.position)));
            }
        const auto distance = [](const std::vector<cv::Point2d>& poly, cv::Point2d p) {
            double best = 1e9;
            for (size_t k = 0; k + 1 < poly.size(); ++k) {
                const cv::Point2d a = poly[k], ab = poly[k + 1] - poly[k];
                const double l2 = ab.dot(ab);
                const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
                best = std::min(best, cv::norm(p - (a + t * ab)));
            }
            return best;
        };
        std::vector<double> worst;
        int w1 = 0, w2 = 0;
        for (size_t i = 0; i < matches.size(); ++i) {
            if (!inl[i] || !matches[i].measured || veinOf[i] < 0)
                continue;
            const size_t v = static_cast<size_t>(veinOf[i]);
            const double e = std::max(distance(projL[v], cv::Point2d(matches[i].leftPixel)),
                                      distance(projR[v], cv::Point2d(matches[i].rightPixel)));
            worst.push_back(e);
            w1 += e <= 1.0;
            w2 += e <= 2.0;
        }
        f.reprojected = static_cast<int>(worst.size());
        f.reprojWithin1px = worst.empty() ? 0 : static_cast<double>(w1) / worst.size();
        f.reprojWithin2px = worst.empty() ? 0 : static_cast<double>(w2) / worst.size();
        f.reprojMedianPx = quantile(worst, 0.5);
    }
    return f;
}

ProjectorFigures evaluateProjector(const sim::GroundTruth& gt, const TruthIndex& truth,
                                   const cv::Mat& frame) {
    return evaluateProjector(gt, truth, frame, gt.projectorVeinMask());
}

ProjectorFigures evaluateProjector(const sim::GroundTruth& gt, const TruthIndex& truth,
                                   const cv::Mat& frame, const cv::Mat& footprint) {
    ProjectorFigures f;
    if (footprint.empty() || frame.empty())
        return f;
    cv::Mat notFoot = footprint == 0;
    cv::Mat distFoot;
    cv::distanceTransform(notFoot, distFoot, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    cv::Mat gray;
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    cv::Mat drawn = gray > 0;
    int n = 0, ok = 0;
    for (int y = 0; y < drawn.rows; ++y)
        for (int x = 0; x < drawn.cols; ++x)
            if (drawn.at<uint8_t>(y, x)) {
                ++n;
                ok += distFoot.at<float>(y, x) <= 1.0f;
            }
    f.drawnPixels = n;
    f.drawnWithin1px = n ? static_cast<double>(ok) / n : 0;
    cv::Mat notDrawn = drawn == 0;
    cv::Mat distDrawn;
    cv::distanceTransform(notDrawn, distDrawn, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    int c = 0, cok = 0;
    for (size_t v = 0; v < truth.veins().size(); ++v)
        for (size_t k = 0; k < truth.veins()[v].points.size(); ++k)
            if (const auto px = projectorCentrePixel(gt, truth, footprint, v, k)) {
                ++c;
                cok += distDrawn.at<float>(*px) <= 2.0f;
            }
    f.centrePixels = c;
    f.centreDrawnWithin2px = c ? static_cast<double>(cok) / c : 0;
    return f;
}

std::optional<cv::Point> projectorCentrePixel(const sim::GroundTruth& gt, const TruthIndex& truth,
                                              size_t v, size_t k) {
    return projectorCentrePixel(gt, truth, gt.projectorVeinMask(), v, k);
}

std::optional<cv::Point> projectorCentrePixel(const sim::GroundTruth& gt, const TruthIndex& truth,
                                              const cv::Mat& footprint, size_t v, size_t k) {
    const geometry::Rig& rig = gt.rig();
    if (footprint.empty() || !rig.projector || !rig.leftToProjector ||
        !truth.visibleInBoth(static_cast<int>(v), static_cast<int>(k)))
        return std::nullopt;
    const cv::Vec3d q = rig.leftToProjector->apply(truth.veins()[v].points[k]);
    if (!(q[2] > 0))
        return std::nullopt;
    const cv::Point2d px = rig.projector->project(q);
    const cv::Point p(static_cast<int>(std::lround(px.x)), static_cast<int>(std::lround(px.y)));
    if (p.x < 0 || p.y < 0 || p.x >= footprint.cols || p.y >= footprint.rows)
        return std::nullopt;
    if (!footprint.at<uint8_t>(p))
        return std::nullopt; // not lit by the projector there (shadow) or not in its footprint
    return p;
}

SegmentationFigures evaluateSegmentation(const TruthIndex& truth, const sim::ViewCentrelines& left,
                                         const sim::ViewCentrelines& right,
                                         const segmentation::CenterlineGraph& lg,
                                         const segmentation::CenterlineGraph& rg, double tol) {
    SegmentationFigures f;
    std::vector<double> dl, dr;
    int n = 0, fl = 0, fr = 0, fb = 0;
    std::vector<cv::Point2d> trueL, trueR;
    for (size_t v = 0; v < truth.veins().size(); ++v)
        for (size_t k = 0; k < truth.veins()[v].points.size(); ++k) {
            if (v < left.size() && left[v][k])
                trueL.push_back(*left[v][k]);
            if (v < right.size() && right[v][k])
                trueR.push_back(*right[v][k]);
            if (!truth.visibleInBoth(static_cast<int>(v), static_cast<int>(k)))
                continue;
            ++n;
            const double a = nearestPx(*left[v][k], lg), b = nearestPx(*right[v][k], rg);
            fl += a <= tol;
            fr += b <= tol;
            fb += a <= tol && b <= tol;
            if (a <= tol)
                dl.push_back(a);
            if (b <= tol)
                dr.push_back(b);
        }
    f.foundLeft = n ? static_cast<double>(fl) / n : 0;
    f.foundRight = n ? static_cast<double>(fr) / n : 0;
    f.foundBoth = n ? static_cast<double>(fb) / n : 0;
    f.medianLeftPx = quantile(dl, 0.5);
    f.medianRightPx = quantile(dr, 0.5);
    const auto precision = [&](const segmentation::CenterlineGraph& g,
                               const std::vector<cv::Point2d>& t) {
        if (g.points.empty())
            return 0.0;
        int ok = 0;
        for (const auto& q : g.points) {
            double best = 1e9;
            for (const auto& p : t)
                best = std::min(best, std::hypot(q.position.x - p.x, q.position.y - p.y));
            ok += best <= tol;
        }
        return static_cast<double>(ok) / g.points.size();
    };
    f.precisionLeft = precision(lg, trueL);
    f.precisionRight = precision(rg, trueR);
    return f;
}

} // namespace vl::stereo_test
