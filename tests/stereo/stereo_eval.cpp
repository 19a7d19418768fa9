// stereo_eval.cpp - the 3D vein reconstruction on a simulated capture, scored against its ground
// truth: the tool behind the figures of the tests and the issue notes, and for tuning.
//
//   stereo_eval CAPTURE [--frame N] [--prior plane|skinplane|skinsurface] [--skin scan|truth|none]
//                       [--priors] [--dump DIR] [--repeat K]
//   --set KEY=V tries a parameter (the matcher's, the fit's, and of the segmentation threshold,
//   lowThreshold, sideSigmas, minBranchContrast, minBranchPx, minAreaPx2, gapMaxPx,
//   surfaceLineHalfWidthPx, fuzzyWidthFactor, profileFitAlongPx, profileFitMaxShiftPx,
//   handFingerRootMarginPx, handBorderPx, and the 2D overlay's overlay2dWidthScale,
//   overlay2dVeinDepthMm,
//   skinShading = 0/1: the scan's shading divided out of the frames, as the daemon does when the
//   skin is scanned).
//   --priors compares the initial transfers (calibrated planes, skin, ORB/AKAZE/SIFT on the fused
//   vein feature images) on the true correspondences; --dump writes debug images.
//   RAYS=1 splits each reconstructed point's error into its parts along and across the left
//   camera's ray (the depth the disparity gives, and the left centreline's own offset).
//   COVER=1 says where the completeness is lost: true points both segmentations found and the
//   3D veins do not cover, across and along the epipolar lines, and why (a sample 1-3 mm off,
//   the nearest left point unmatched; along them, whether its branch or a neighbour has runs).
//   NODEEXT=1 scores each run the matcher continued across a node (MatchParams::
//   maxNodeExtendPx): its left points' distance to the true centreline and its range error.
//   DISP=1 splits the measured matches' disparity error into each view's centre error along
//   its rectified row (DISP=all: one line per match); PROV=1 scores samples by the kind of
//   their nearest match (measured or interpolated). PMISS=1 says where the projector's figure
//   is lost: the true projector centreline not drawn within 2 px, by what the 2D stages had at
//   its place in each view (a centreline within 5 px, the mask, nothing; then its contrast,
//   whether it lies outside the analysed hand, and whether the Hessian's rough segmentation
//   had it). OVERLAY_SWEEP=1 scores the 2D overlay's band at widths 0.4-0.8 and depths 1-3 mm;
//   OVERLAY_PLANE=1 the band and the mask through the plane at the skin's median depth (the
//   warp the daemon uses once the hand is off its scan).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hal/io/capture_dir.h"
#include "hal/io/ply_file.h"
#include "hal/sim/ground_truth.h"
#include "pipeline/render/centerline_band.h"
#include "pipeline/render/plane_warp.h"
#include "pipeline/render/surface_warp.h"
#include "pipeline/render/vein_projection.h"
#include "pipeline/segmentation/segmenter.h"
#include "pipeline/stereo/feature_homography.h"
#include "pipeline/stereo/transfer_prior.h"
#include "pipeline/stereo/triangulator.h"
#include "pipeline/stereo/vein_reconstructor.h"
#include "pipeline/structured_light/skin_scanner.h"
#include "pipeline/structured_light/skin_shading.h"
#include "tests/stereo/simulated_capture.h"
#include "tests/stereo/stereo_metrics.h"
#include "tests/stereo/truth_graphs.h"

namespace fs = std::filesystem;
using namespace vl;

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

int usage() {
    std::fprintf(stderr, "usage: stereo_eval CAPTURE [--frame N] [--prior plane|skinplane|"
                         "skinsurface] [--skin scan|truth|none] [--priors] [--dump DIR] "
                         "[--repeat K]\n");
    return 2;
}

// Transfer error of a prior on the true correspondences (rectified px).
struct PriorScore {
    double median = 0, p95 = 0;
    double correct = 0; // share of truly matched left points whose best candidate is correct
};

PriorScore scorePrior(const stereo::StereoGeometry& g, const stereo::TransferModel& m,
                      const stereo_test::TruthIndex& truth, const sim::ViewCentrelines& left,
                      const sim::ViewCentrelines& right) {
    std::vector<double> e;
    for (size_t v = 0; v < truth.veins().size(); ++v)
        for (size_t k = 0; k < truth.veins()[v].points.size(); ++k) {
            if (!truth.visibleInBoth(static_cast<int>(v), static_cast<int>(k)))
                continue;
            const cv::Point2d a = g.rectify(stereo::Side::Left, *left[v][k]);
            const cv::Point2d b = g.rectify(stereo::Side::Right, *right[v][k]);
            e.push_back(cv::norm(m.map(a) - b));
        }
    PriorScore s;
    s.median = stereo_test::quantile(e, 0.5);
    s.p95 = stereo_test::quantile(e, 0.95);
    return s;
}

cv::Mat overlay(const cv::Mat& image, const segmentation::CenterlineGraph& g,
                const sim::ViewCentrelines& truth) {
    cv::Mat out;
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
    for (const auto& v : truth)
        for (const auto& p : v)
            if (p)
                cv::circle(out, cv::Point(static_cast<int>(p->x), static_cast<int>(p->y)), 1,
                           cv::Scalar(0, 255, 255), -1);
    for (const auto& b : g.branches) {
        const auto pts = g.pointsOf(b);
        for (size_t i = 1; i < pts.size(); ++i)
            cv::line(out, pts[i - 1].position, pts[i].position, cv::Scalar(0, 0, 255), 1);
    }
    return out;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2)
        return usage();
    const fs::path captureDir = argv[1];
    int frame = -1;
    std::string prior = "plane", skinMode = "scan", dump; // the daemon's default prior
    bool priors = false;
    int repeat = 1;
    double oracleNoise = -1;    // >= 0: graphs from the ground truth with this noise (px)
    std::vector<int> hideRight; // oracle: true veins left out of the right view
    stereo::StereoParams params;
    segmentation::SegmentationParams segParams;
    render::CenterlineBandParams bandParams;
    double overlayDepthMm = 2.0; // as [pipeline] overlay_2d_vein_depth_mm
    // --set name=value for the parameters tuned most.
    const auto setParam = [&](const std::string& kv) {
        const size_t eq = kv.find('=');
        if (eq == std::string::npos)
            return false;
        const std::string k = kv.substr(0, eq);
        const double v = std::atof(kv.substr(eq + 1).c_str());
        auto& m = params.match;
        auto& f = params.fit;
        if (k == "segmentMm")
            f.segmentMm = v;
        else if (k == "smoothness")
            f.smoothness = v;
        else if (k == "radiusSegmentMm")
            f.radiusSegmentMm = v;
        else if (k == "widthScale")
            f.widthScale = v;
        else if (k == "minOutlierMm")
            f.minOutlierMm = v;
        else if (k == "minEpipolarAngleDeg")
            m.minEpipolarAngleDeg = v;
        else if (k == "maxAngleDeg")
            m.maxAngleDeg = v;
        else if (k == "minDepthMm")
            m.minDepthMm = v;
        else if (k == "maxDepthMm")
            m.maxDepthMm = v;
        else if (k == "minVeinDepthMm")
            f.minVeinDepthMm = v;
        else if (k == "minRunDepthMm")
            m.minRunDepthMm = v;
        else if (k == "skinSmoothPx")
            m.skinSmoothPx = v;
        else if (k == "minDifferencePx")
            m.minDifferencePx = v;
        else if (k == "differenceSigmas")
            m.differenceSigmas = v;
        else if (k == "skinMaxDifferencePx")
            m.skinMaxDifferencePx = v;
        else if (k == "branchSwitchCost")
            m.branchSwitchCost = v;
        else if (k == "minRunPx")
            m.minRunPx = v;
        else if (k == "runStartCost")
            m.runStartCost = v;
        else if (k == "breakPx")
            m.breakPx = v;
        else if (k == "smoothPx")
            m.smoothPx = v;
        else if (k == "maxExtendPx")
            m.maxExtendPx = v;
        else if (k == "maxNodeExtendPx")
            m.maxNodeExtendPx = v;
        else if (k == "nodeReachPx")
            m.nodeReachPx = v;
        else if (k == "unmeasuredMinPx")
            m.unmeasuredMinPx = v;
        else if (k == "unmeasuredClearancePx")
            m.unmeasuredClearancePx = v;
        else if (k == "unmeasuredMinContrast")
            m.unmeasuredMinContrast = v;
        else if (k == "unmeasuredMaxContrast")
            m.unmeasuredMaxContrast = v;
        else if (k == "maxGapPx")
            m.maxGapPx = v;
        else if (k == "depthPriorConditioning")
            m.depthPriorConditioning = v;
        else if (k == "depthPriorMinConditioning")
            m.depthPriorMinConditioning = v;
        else if (k == "depthPriorMm")
            m.depthPriorMm = v;
        else if (k == "faintMinConditioning")
            m.faintMinConditioning = v;
        else if (k == "faintBranchContrast")
            m.faintBranchContrast = v;
        else if (k == "veinDepthMm")
            params.prior.veinDepthMm = v;
        else if (k == "maxGrazingDeg")
            params.prior.maxGrazingDeg = v;
        else if (k == "threshold")
            segParams.hessian.threshold = v;
        else if (k == "lowThreshold")
            segParams.hessian.lowThreshold = v;
        else if (k == "minBranchPx")
            segParams.centerline.minBranchPx = v;
        else if (k == "minAreaPx2")
            segParams.centerline.minAreaPx2 = v;
        else if (k == "gapMaxPx")
            segParams.centerline.gapMaxPx = v;
        else if (k == "surfaceLineHalfWidthPx")
            segParams.centerline.surfaceLineHalfWidthPx = v;
        else if (k == "sideSigmas")
            segParams.hessian.sideSigmas = v;
        else if (k == "minBranchContrast")
            segParams.centerline.minBranchContrast = v;
        else if (k == "minBranchContrastShaded")
            segParams.centerline.minBranchContrastShaded = v;
        else if (k == "fuzzyWidthFactor")
            segParams.refine.fuzzyWidthFactor = v;
        else if (k == "profileFitAlongPx")
            segParams.centerline.profileFitAlongPx = static_cast<int>(v);
        else if (k == "profileFitMaxShiftPx")
            segParams.centerline.profileFitMaxShiftPx = v;
        else if (k == "skinShading")
            segParams.skinShading = v != 0;
        else if (k == "handFingerRootMarginPx")
            segParams.hand.fingerRootMarginPx = v;
        else if (k == "handBorderPx")
            segParams.hand.borderPx = v;
        else if (k == "overlay2dWidthScale")
            bandParams.widthScale = v;
        else if (k == "overlay2dVeinDepthMm")
            overlayDepthMm = v;
        else
            return false;
        return true;
    };
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        const auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
        if (a == "--frame")
            frame = std::atoi(next().c_str());
        else if (a == "--prior")
            prior = next();
        else if (a == "--skin")
            skinMode = next();
        else if (a == "--priors")
            priors = true;
        else if (a == "--dump")
            dump = next();
        else if (a == "--set") {
            if (!setParam(next()))
                return usage();
        } else if (a == "--hide-right")
            hideRight.push_back(std::atoi(next().c_str()));
        else if (a == "--oracle")
            oracleNoise = std::atof(next().c_str());
        else if (a == "--repeat")
            repeat = std::max(1, std::atoi(next().c_str()));
        else
            return usage();
    }
    auto simulated = stereo_test::openSimulatedCapture(captureDir);
    if (!simulated) {
        std::fprintf(stderr, "%s\n", simulated.error().message.c_str());
        return 2;
    }
    const io::Capture* capture = &simulated->capture;
    const geometry::Rig* rig = &simulated->rig;
    const sim::GroundTruth* gt = &simulated->gt;
    if (frame < 0)
        frame = capture->nirFrames.front();
    const int gtFrame =
        static_cast<int>(std::find(capture->nirFrames.begin(), capture->nirFrames.end(), frame) -
                         capture->nirFrames.begin());
    auto lv = gt->view(io::View::Left, gtFrame), rv = gt->view(io::View::Right, gtFrame);
    if (!lv || !rv) {
        std::fprintf(stderr, "ground truth views missing\n");
        return 2;
    }
    const stereo_test::TruthIndex truth(gt->veins(gtFrame), lv->centrelines, rv->centrelines);

    auto left = io::loadNir(*capture, io::View::Left, frame);
    auto right = io::loadNir(*capture, io::View::Right, frame);
    if (!left || !right)
        return 2;

    // Skin.
    std::shared_ptr<const structured_light::SkinModel> skin;
    if (skinMode == "scan" && capture->gray) {
        const auto t = Clock::now();
        structured_light::SkinScanner scanner(*rig, *capture->gray, {});
        auto l = io::loadGray(*capture, io::View::Left);
        auto r = io::loadGray(*capture, io::View::Right);
        if (l && r) {
            auto m = scanner.scan(*l, *r);
            if (m)
                skin = *m;
            else
                std::fprintf(stderr, "skin scan: %s\n", m.error().message.c_str());
        }
        std::printf("skin scan: %.0f ms, %d nodes\n", msSince(t), skin ? skin->validNodes() : 0);
    } else if (skinMode == "truth") {
        std::vector<cv::Point3f> pts;
        auto ply = io::readPly(captureDir / "gt" / "skin.ply");
        if (ply) {
            // The true skin is sampled every 0.5 mm (about 3 px): one point per node suffices.
            structured_light::SkinModelParams sp;
            sp.minPointsPerNode = 1;
            sp.gridStepPx = 6;
            skin = std::make_shared<structured_light::SkinModel>(
                structured_light::SkinModel::build(*ply, rig->left, sp));
        }
    }

    // Segmentation.
    segmentation::Segmenter segL(segParams), segR(segParams);
    segmentation::SegmentationResult resL, resR;
    if (skin && segParams.skinShading) { // as the daemon's 3D path and `veinlight process`
        const auto t = Clock::now();
        auto l = structured_light::skinShading(*skin, *rig, 0);
        auto r = structured_light::skinShading(*skin, *rig, 1);
        if (l)
            segL.setShading(*l);
        if (r)
            segR.setShading(*r);
        std::printf("skin shading: %.0f ms%s%s\n", msSince(t), l ? "" : ", none for the left view",
                    r ? "" : ", none for the right view");
    }
    double segMs = 0;
    for (int k = 0; k < repeat; ++k) {
        const auto t = Clock::now();
        if (!segL.run(*left, cv::Mat(), resL) || !segR.run(*right, cv::Mat(), resR)) {
            std::fprintf(stderr, "segmentation failed\n");
            return 1;
        }
        segMs = msSince(t);
    }
    if (oracleNoise >= 0) {
        stereo_test::OracleNoise nz;
        nz.positionPx = oracleNoise;
        nz.widthFraction = 0.05 * (oracleNoise > 0);
        const auto veins = gt->veins(gtFrame);
        resL.graph = stereo_test::graphFromTruth(veins, lv->centrelines, rig->left, {}, nz);
        nz.seed = 2;
        resR.graph = stereo_test::graphFromTruth(veins, rv->centrelines, rig->right,
                                                 rig->leftToRight, nz, hideRight);
        std::printf("oracle graphs (noise %.2f px)\n", oracleNoise);
    }
    std::printf("segmentation: %.1f ms (both views), %zu + %zu points, %zu + %zu branches\n", segMs,
                resL.graph.points.size(), resR.graph.points.size(), resL.graph.branches.size(),
                resR.graph.branches.size());
    const auto sf = stereo_test::evaluateSegmentation(truth, lv->centrelines, rv->centrelines,
                                                      resL.graph, resR.graph);
    std::printf("segmentation vs truth: found (2 px) left %.3f right %.3f both %.3f; median "
                "%.2f / %.2f px; precision %.3f / %.3f\n",
                sf.foundLeft, sf.foundRight, sf.foundBoth, sf.medianLeftPx, sf.medianRightPx,
                sf.precisionLeft, sf.precisionRight);

    if (prior == "plane")
        params.prior.source = stereo::PriorSource::Plane;
    else if (prior == "skinplane")
        params.prior.source = stereo::PriorSource::SkinPlane;
    else if (prior == "skinsurface")
        params.prior.source = stereo::PriorSource::SkinSurface;
    else
        return usage();
    stereo::VeinReconstructor recon(*rig, params);
    recon.setSkin(skin);
    stereo::VeinFrame out;
    for (int k = 0; k < repeat; ++k) {
        stereo::StereoFrame f{&resL.graph, &resR.graph, &*left, &*right, segMs};
        if (auto s = recon.reconstruct(f, out); !s) {
            std::fprintf(stderr, "reconstruct: %s\n", s.error().message.c_str());
            return 1;
        }
    }
    const auto& ms = out.report.match;
    const auto& tm = out.report.timing;
    std::printf(
        "matching: %d/%d left points with candidates (%d along epipolar lines), %d "
        "measured + %d interpolated, %d runs (%d short, %d conflicting, %d shallow, %d "
        "faint along epipolar lines dropped, %d across nodes), residual %.2f px, D limit %.1f px\n",
        ms.candidatePoints, ms.leftPoints, ms.parallelPoints, ms.measured, ms.interpolated, ms.runs,
        ms.shortRuns, ms.conflictRuns, ms.shallowRuns, ms.faintRuns, ms.nodeExtensions,
        ms.residualSigmaPx, ms.maxDifferencePx);
    std::printf("timing: matching %.2f ms, triangulation %.2f, fitting %.2f, depth %.2f, "
                "tracker start %.2f\n",
                tm.matchingMs, tm.triangulationMs, tm.fittingMs, tm.depthMs, tm.trackingMs);
    std::printf("veins: %zu, %zu samples, %.0f mm (%d dropped as lying on the skin)\n",
                out.veins.veins.size(), out.veins.samples.size(), out.veins.totalLengthMm(),
                out.report.shallowVeins);
    for (size_t v = 0; v < out.veins.veins.size(); ++v) {
        std::vector<double> d, depth;
        int within = 0;
        for (const auto& s : out.veins.samplesOf(out.veins.veins[v])) {
            d.push_back(truth.nearest(cv::Vec3d(s.position)).distance);
            within += d.back() <= 1.0 ? 1 : 0;
            if (s.depthMm == s.depthMm)
                depth.push_back(s.depthMm);
        }
        // The evidence under the vein: its left branch's measured matches, how far along the
        // branch they spread, and how well their crossings are conditioned.
        int measured = 0, interpolated = 0;
        float arcMin = 1e9f, arcMax = -1e9f, allMin = 1e9f, allMax = -1e9f;
        std::vector<double> cond;
        const auto& lb = resL.graph.branches[static_cast<size_t>(out.veins.veins[v].leftBranch)];
        for (const auto& m : recon.matches().matches) {
            const auto lp = static_cast<uint32_t>(m.leftPoint);
            if (lp < lb.firstPoint || lp >= lb.firstPoint + lb.pointCount)
                continue;
            allMin = std::min(allMin, m.leftArc);
            allMax = std::max(allMax, m.leftArc);
            if (m.measured) {
                ++measured;
                arcMin = std::min(arcMin, m.leftArc);
                arcMax = std::max(arcMax, m.leftArc);
                cond.push_back(m.conditioning);
            } else {
                ++interpolated;
            }
        }
        std::printf("  vein %zu: left branch %d, %.1f mm, to truth median %.2f max %.2f mm, depth "
                    "%.2f mm; %d measured over %.0f of %.0f px, %d interpolated, conditioning "
                    "%.2f, contrast %.3f, within 1 mm %d of %zu%s\n",
                    v, out.veins.veins[v].leftBranch, out.veins.veins[v].lengthMm,
                    stereo_test::quantile(d, 0.5), stereo_test::quantile(d, 1.0),
                    stereo_test::quantile(depth, 0.5), measured, measured ? arcMax - arcMin : 0.f,
                    allMax - allMin, interpolated, stereo_test::quantile(cond, 0.5),
                    static_cast<double>(resL.graph.meanContrast(lb)), within, d.size(),
                    lb.faint ? " (faint)" : "");
    }
    if (std::getenv("RAYS")) {
        // Where the error lies: along the left camera's ray (depth) or across it.
        std::vector<double> along, across;
        int acrossWithin = 0;
        for (const auto& smp : out.veins.samples) {
            const cv::Vec3d p(smp.position);
            const auto n = truth.nearest(p);
            if (n.vein < 0)
                continue; // no true vein in this frame
            const cv::Vec3d e = p - truth.pointAt(n), r = p / cv::norm(p);
            const double a = e.dot(r);
            along.push_back(std::abs(a));
            across.push_back(cv::norm(e - a * r));
            acrossWithin += across.back() <= 1.0;
        }
        std::printf("rays: error along the left ray median %.3f p95 %.3f, across median %.3f p95 "
                    "%.3f, across within 1 mm %.4f\n",
                    stereo_test::quantile(along, 0.5), stereo_test::quantile(along, 0.95),
                    stereo_test::quantile(across, 0.5), stereo_test::quantile(across, 0.95),
                    along.empty()
                        ? 0.0
                        : static_cast<double>(acrossWithin) / static_cast<double>(along.size()));
    }
    if (std::getenv("PROV")) {
        // Whether a sample's error comes with its evidence: each sample, projected into the left
        // view, takes the kind of the match nearest to it there (measured, or interpolated
        // along the branch from measured ones).
        int n[2] = {0, 0}, within[2] = {0, 0}; // [0] interpolated, [1] measured
        for (const auto& smp : out.veins.samples) {
            const cv::Point2d px = rig->left.project(cv::Vec3d(smp.position));
            double best = 1e18;
            int kind = -1;
            for (const auto& m : recon.matches().matches) {
                const cv::Point2f q = resL.graph.points[static_cast<size_t>(m.leftPoint)].position;
                const double d2 = (q.x - px.x) * (q.x - px.x) + (q.y - px.y) * (q.y - px.y);
                if (d2 < best) {
                    best = d2;
                    kind = m.measured ? 1 : 0;
                }
            }
            if (kind < 0)
                continue;
            ++n[kind];
            within[kind] += truth.nearest(cv::Vec3d(smp.position)).distance <= 1.0 ? 1 : 0;
        }
        std::printf("provenance: %d samples nearest a measured match, within 1 mm %.4f; %d "
                    "nearest an interpolated one, within 1 mm %.4f\n",
                    n[1], n[1] ? static_cast<double>(within[1]) / n[1] : 0.0, n[0],
                    n[0] ? static_cast<double>(within[0]) / n[0] : 0.0);
    }
    if (std::getenv("DISP")) {
        // Where a measured match's disparity error comes from: each view's centre error along
        // its rectified row (against the true centreline of the same vein, crossed at that row).
        const auto& g = recon.geometry();
        const auto crossing = [&](const std::vector<std::optional<cv::Point2d>>& line,
                                  stereo::Side side, double y, double x, double& bestX) {
            double best = 1e9;
            for (size_t k = 0; k + 1 < line.size(); ++k) {
                if (!line[k] || !line[k + 1])
                    continue;
                const cv::Point2d a = g.rectify(side, *line[k]), b = g.rectify(side, *line[k + 1]);
                if ((a.y - y) * (b.y - y) > 0 || a.y == b.y)
                    continue;
                const double cx = a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y);
                if (std::abs(cx - x) < std::abs(best - x))
                    best = cx;
            }
            bestX = best;
            return std::abs(best - x);
        };
        const bool everyMatch = std::string(std::getenv("DISP")) == "all";
        std::vector<double> eL, eR, eD, sL, sR;
        double sLR = 0, sLL = 0, sRR = 0;
        for (const auto& m : recon.matches().matches) {
            if (!m.measured)
                continue;
            double bestV = 1e9, xl = 0, xr = 0;
            size_t vBest = 0;
            for (size_t v = 0; v < truth.veins().size(); ++v) {
                double a = 0, b = 0;
                const double dl =
                    crossing(lv->centrelines[v], stereo::Side::Left, m.leftRect.y, m.leftRect.x, a);
                const double dr = crossing(rv->centrelines[v], stereo::Side::Right, m.rightRect.y,
                                           m.rightRect.x, b);
                if (dl + dr < bestV) {
                    bestV = dl + dr;
                    vBest = v;
                    xl = a;
                    xr = b;
                }
            }
            if (bestV > 20)
                continue;
            const double el = m.leftRect.x - xl, er = m.rightRect.x - xr;
            eL.push_back(std::abs(el));
            eR.push_back(std::abs(er));
            eD.push_back(std::abs(el - er));
            sL.push_back(el);
            sR.push_back(er);
            sLR += el * er;
            sLL += el * el;
            sRR += er * er;
            if (everyMatch) {
                // Distance to the nearest junction node and to the nearest end node of the left
                // graph, and to the nearest other true vein in the left view, px.
                double junction = 1e9, end = 1e9, other = 1e9;
                for (const auto& nd : resL.graph.nodes) {
                    const double dd = cv::norm(nd.position - m.leftPixel);
                    if (nd.kind == segmentation::NodeKind::End)
                        end = std::min(end, dd);
                    else
                        junction = std::min(junction, dd);
                }
                for (size_t v = 0; v < truth.veins().size(); ++v) {
                    if (v == vBest)
                        continue;
                    for (const auto& q : lv->centrelines[v])
                        if (q)
                            other = std::min(other, cv::norm(*q - cv::Point2d(m.leftPixel)));
                }
                std::printf("dispm %.3f %.3f %.3f %.3f %.2f %.1f %.1f %.1f\n", m.conditioning, el,
                            er, m.priorShiftMm, m.leftWidth, junction, end, other);
            }
        }
        int over1 = 0;
        for (const double d : eD)
            over1 += d > 1.0;
        std::printf("disp: %zu measured; row error left median %.3f p90 %.3f, right %.3f / %.3f, "
                    "disparity %.3f / %.3f, over 1 px %.3f; bias left %+.3f right %+.3f; corr "
                    "%.3f\n",
                    eD.size(), stereo_test::quantile(eL, 0.5), stereo_test::quantile(eL, 0.9),
                    stereo_test::quantile(eR, 0.5), stereo_test::quantile(eR, 0.9),
                    stereo_test::quantile(eD, 0.5), stereo_test::quantile(eD, 0.9),
                    eD.empty() ? 0.0 : static_cast<double>(over1) / eD.size(),
                    stereo_test::quantile(sL, 0.5), stereo_test::quantile(sR, 0.5),
                    sLR / std::sqrt(sLL * sRR + 1e-12));
    }
    if (std::getenv("NODEEXT")) {
        // The node extensions are the matcher's last runs.
        const auto& mr = recon.matches();
        const size_t firstExtension = mr.runs.size() - static_cast<size_t>(mr.stats.nodeExtensions);
        for (size_t r = firstExtension; r < mr.runs.size(); ++r) {
            std::vector<double> lateral, rangeError;
            for (uint32_t i = 0; i < mr.runs[r].count; ++i) {
                const auto& m = mr.matches[mr.runs[r].first + i];
                double best = 1e18;
                cv::Vec3d P;
                for (size_t v = 0; v < truth.veins().size(); ++v)
                    for (size_t k = 0; k < lv->centrelines[v].size(); ++k)
                        if (const auto& q = lv->centrelines[v][k];
                            q && cv::norm(*q - cv::Point2d(m.leftPixel)) < best) {
                            best = cv::norm(*q - cv::Point2d(m.leftPixel));
                            P = truth.veins()[v].points[k];
                        }
                const cv::Vec3d X = recon.geometry().pointFromDisparity(m.leftRect, m.disparity);
                lateral.push_back(best);
                rangeError.push_back(cv::norm(X) - cv::norm(P));
            }
            std::printf("node extension: left branch %d, %u points, to the true centreline "
                        "median %.2f px, range error median %+.2f mm\n",
                        mr.runs[r].leftBranch, mr.runs[r].count,
                        stereo_test::quantile(lateral, 0.5),
                        stereo_test::quantile(rangeError, 0.5));
        }
    }
    if (std::getenv("COVER")) {
        // Where the completeness is lost: the true points visible in both views, whether both
        // segmentations found them (within 5 px), and whether the 3D veins cover them (1 mm),
        // separately for those whose vein runs along its epipolar line (within the matcher's
        // min_epipolar_angle_deg, in rectified coordinates). Brute force: a diagnostic.
        const double sinMin = std::sin(params.match.minEpipolarAngleDeg * std::numbers::pi / 180);
        const auto& g = recon.geometry();
        int n = 0, covered = 0;
        int found[2] = {0, 0}, foundCovered[2] = {0, 0}; // [0] across, [1] along epipolar lines
        int lost[4] = {0, 0, 0, 0};
        int unmatchedDepth[3] = {0, 0, 0}, unmatchedPrior[3] = {0, 0, 0};
        // Along the epipolar lines: 0 a sample within 3 mm; the nearest left point 1 matched,
        // 2 on a branch with matches elsewhere, 3 on a branch without, next to a branch
        // with matches, 4 neither.
        int alongLost[5] = {0, 0, 0, 0, 0};
        std::vector<int32_t> branchOf(resL.graph.points.size(), -1);
        std::vector<uint8_t> hasMatch(resL.graph.branches.size(), 0);
        for (size_t b = 0; b < resL.graph.branches.size(); ++b)
            for (uint32_t q = 0; q < resL.graph.branches[b].pointCount; ++q)
                branchOf[resL.graph.branches[b].firstPoint + q] = static_cast<int32_t>(b);
        // Per left point: 0 unmatched, 1 matched interpolated, 2 matched measured.
        std::vector<uint8_t> matchKind(resL.graph.points.size(), 0);
        for (const auto& m : recon.matches().matches) {
            const size_t q = static_cast<size_t>(m.leftPoint);
            matchKind[q] = std::max<uint8_t>(matchKind[q], m.measured ? 2 : 1);
            hasMatch[static_cast<size_t>(branchOf[q])] = 1;
        }
        const auto nearestLeftPoint = [&](cv::Point2d l) {
            double best = 1e18;
            size_t bi = 0;
            for (size_t q = 0; q < resL.graph.points.size(); ++q) {
                const cv::Point2f a = resL.graph.points[q].position;
                const double d2 = (a.x - l.x) * (a.x - l.x) + (a.y - l.y) * (a.y - l.y);
                if (d2 < best) {
                    best = d2;
                    bi = q;
                }
            }
            return bi;
        };
        const auto alongReason = [&](cv::Point2d l, const cv::Vec3d& p) {
            if (stereo_test::coveredBy(out.veins, p, 3.0))
                return 0;
            const size_t bi = nearestLeftPoint(l);
            if (matchKind[bi])
                return 1;
            const int branch = branchOf[bi];
            if (hasMatch[static_cast<size_t>(branch)])
                return 2;
            for (size_t b = 0; b < resL.graph.branches.size(); ++b)
                if (hasMatch[b] && resL.graph.branchesMeet(branch, static_cast<int>(b)))
                    return 3;
            return 4;
        };
        for (size_t v = 0; v < truth.veins().size(); ++v) {
            const auto& P = truth.veins()[v].points;
            const auto& L = lv->centrelines[v];
            const auto& R = rv->centrelines[v];
            for (size_t k = 1; k + 1 < P.size(); ++k) {
                if (!truth.visibleInBoth(static_cast<int>(v), static_cast<int>(k)))
                    continue;
                ++n;
                const bool c = stereo_test::coveredBy(out.veins, P[k]);
                covered += c;
                if (!L[k - 1] || !L[k + 1] || stereo_test::nearestPx(*L[k], resL.graph) > 5 ||
                    stereo_test::nearestPx(*R[k], resR.graph) > 5)
                    continue;
                const cv::Point2d t = g.rectify(stereo::Side::Left, *L[k + 1]) -
                                      g.rectify(stereo::Side::Left, *L[k - 1]);
                const int along = std::abs(t.y) < sinMin * std::hypot(t.x, t.y) ? 1 : 0;
                ++found[along];
                foundCovered[along] += c;
                if (!c && along == 1)
                    alongLost[alongReason(*L[k], P[k])]++;
                if (!c && along == 0) {
                    // Why not covered: a sample near (1-3 mm: inaccurate), or none; then
                    // whether the nearest left graph point was matched (measured or not).
                    // 0 no sample near, not matched; 1 matched interpolated; 2 matched
                    // measured; 3 a sample within 3 mm.
                    const int kind = stereo_test::coveredBy(out.veins, P[k], 3.0)
                                         ? 3
                                         : matchKind[nearestLeftPoint(*L[k])];
                    ++lost[kind];
                    if (kind == 0 && skin) {
                        // Unmatched: how deep the true point lies along its left ray, and how far
                        // its true disparity is from the skin prior's.
                        if (const auto sp = skin->atPixel(*L[k])) {
                            const double alongRay = cv::norm(P[k]) - cv::norm(sp->point);
                            const cv::Vec3d pv = sp->point - params.prior.veinDepthMm * sp->normal;
                            const double dTrue = g.rectify(stereo::Side::Left, *L[k]).x -
                                                 g.rectify(stereo::Side::Right, *R[k]).x;
                            const double dPrior = g.focal() * g.baseline() / g.rectifiedDepth(pv);
                            ++unmatchedDepth[alongRay < 0.5 ? 0 : alongRay <= 5.0 ? 1 : 2];
                            ++unmatchedPrior[std::abs(dTrue - dPrior) < 3   ? 0
                                             : std::abs(dTrue - dPrior) < 6 ? 1
                                                                            : 2];
                        }
                    }
                }
            }
        }
        const auto share = [](int a, int b) { return b ? static_cast<double>(a) / b : 0.0; };
        std::printf("cover: %d true points in both views, covered %.3f; found in both (5 px) "
                    "across epipolar lines %.3f, covered %.3f; along them %.3f, covered %.3f\n",
                    n, share(covered, n), share(found[0], n), share(foundCovered[0], found[0]),
                    share(found[1], n), share(foundCovered[1], found[1]));
        std::printf("cover lost across: %d found not covered: %d a sample 1-3 mm off, %d no "
                    "sample and unmatched, %d matched interpolated, %d matched measured\n",
                    lost[0] + lost[1] + lost[2] + lost[3], lost[3], lost[0], lost[1], lost[2]);
        std::printf("cover lost along: %d found not covered: %d a sample 1-3 mm off, %d matched, "
                    "%d on a matched branch, %d next to one, %d apart\n",
                    alongLost[0] + alongLost[1] + alongLost[2] + alongLost[3] + alongLost[4],
                    alongLost[0], alongLost[1], alongLost[2], alongLost[3], alongLost[4]);
        std::printf("cover unmatched: true depth along the ray < 0.5 mm %d, 0.5-5 mm %d, > 5 mm "
                    "%d; true disparity from the skin prior's < 3 px %d, 3-6 px %d, >= 6 px %d\n",
                    unmatchedDepth[0], unmatchedDepth[1], unmatchedDepth[2], unmatchedPrior[0],
                    unmatchedPrior[1], unmatchedPrior[2]);
    }
    const auto af = stereo_test::evaluate(truth, out.veins, &recon);
    std::printf("accuracy: median %.3f mm, p95 %.3f mm, within 1 mm %.4f; completeness %.3f "
                "(visible in both: %d points; any view %.3f)\n",
                af.medianMm, af.p95Mm, af.within1mm, af.completeness, af.visibleBoth,
                af.completenessAny);
    std::printf("radius: median error %.3f mm (bias %+.3f); depth: median error %.3f mm (bias "
                "%+.3f, %d samples)\n",
                af.radiusMedianErrMm, af.radiusBiasMm, af.depthMedianErrMm, af.depthBiasMm,
                af.depthSamples);
    std::printf("reprojection: %d matched points, within 1 px %.4f, within 2 px %.4f, median "
                "%.3f px\n",
                af.reprojected, af.reprojWithin1px, af.reprojWithin2px, af.reprojMedianPx);
    if (!out.unmeasured.veins.empty()) {
        // Placed at the frame's vein depth: judged on the skin (the projector line), not in 3D.
        const auto uf = stereo_test::evaluate(truth, out.unmeasured);
        std::printf("unmeasured: %zu stretches, %zu samples, %.0f mm; within 1 mm of a true vein "
                    "in 3D %.4f, radius error median %.3f mm (bias %+.3f) (not in the figures "
                    "above)\n",
                    out.unmeasured.veins.size(), out.unmeasured.samples.size(),
                    out.unmeasured.totalLengthMm(), uf.within1mm, uf.radiusMedianErrMm,
                    uf.radiusBiasMm);
    }
    cv::Mat projector;
    if (auto vp = render::VeinProjector::create(*rig)) {
        const auto ps = vp->draw(out.veins, projector, &out.unmeasured);
        const auto pf = stereo_test::evaluateProjector(*gt, truth, projector);
        std::printf("projector: %d px drawn in %.2f ms, within 1 px of the footprint %.4f; true "
                    "centreline drawn within 2 px %.4f (%d)\n",
                    ps.pixels, ps.ms, pf.drawnWithin1px, pf.centreDrawnWithin2px, pf.centrePixels);
        if (std::getenv("PMISS")) {
            // Where the true projector centreline is not drawn within 2 px: what the 2D stages
            // had at its true place in each view (a centreline within 5 px, or the mask), and,
            // where neither view had anything, the true vein's contrast there.
            cv::Mat gray, distDrawn;
            cv::cvtColor(projector, gray, cv::COLOR_BGR2GRAY);
            cv::distanceTransform(gray == 0, distDrawn, cv::DIST_L2, cv::DIST_MASK_PRECISE);
            int kinds[6] = {0, 0, 0, 0, 0, 0}, byContrast[3] = {0, 0, 0}, total = 0;
            int bothNear = 0; // of "both centrelines": drawn 2-4 px away (misplaced, not missed)
            int outside = 0;  // of "nothing": outside the analysed hand (without the fingers)
            // Of "nothing" inside: the Hessian's rough segmentation within 1 working px there
            // in both views (the later stages dropped it) and in neither.
            int roughBoth = 0, roughNone = 0;
            const int ds = segParams.downsample;
            const auto workPixel = [ds](cv::Point2d p) {
                return cv::Point(static_cast<int>(p.x) / ds, static_cast<int>(p.y) / ds);
            };
            const auto analysed = [&](const segmentation::Segmenter& s, cv::Point2d p) {
                const cv::Mat1b& a = s.workAnalysis();
                const cv::Point q = workPixel(p);
                return q.x >= 0 && q.y >= 0 && q.x < a.cols && q.y < a.rows && a(q) != 0;
            };
            const auto rough = [&](const segmentation::Segmenter& s, cv::Point2d p) {
                const cv::Mat1b& r = s.features().rough; // of the work ROI
                const cv::Point q = workPixel(p) - s.workRoi().tl();
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const cv::Point n(q.x + dx, q.y + dy);
                        if (n.x >= 0 && n.y >= 0 && n.x < r.cols && n.y < r.rows && r(n) != 0)
                            return true;
                    }
                return false;
            };
            for (size_t v = 0; v < truth.veins().size(); ++v)
                for (size_t k = 0; k < truth.veins()[v].points.size(); ++k) {
                    const auto px = stereo_test::projectorCentrePixel(*gt, truth, v, k);
                    if (!px)
                        continue;
                    ++total;
                    const auto& L = lv->centrelines[v][k];
                    const auto& R = rv->centrelines[v][k];
                    if (distDrawn.at<float>(*px) <= 2.0f || !L || !R)
                        continue;
                    const bool fl = stereo_test::nearestPx(*L, resL.graph) <= 5;
                    const bool fr = stereo_test::nearestPx(*R, resR.graph) <= 5;
                    const bool ml = resL.mask.at<uint8_t>(cvRound(L->y), cvRound(L->x)) != 0;
                    const bool mr = resR.mask.at<uint8_t>(cvRound(R->y), cvRound(R->x)) != 0;
                    const int kind = fl && fr   ? 0
                                     : fl       ? 1
                                     : fr       ? 2
                                     : ml && mr ? 3
                                     : ml || mr ? 4
                                                : 5;
                    ++kinds[kind];
                    if (kind == 0 && distDrawn.at<float>(*px) <= 4.0f)
                        ++bothNear;
                    if (kind == 5) {
                        const double c = truth.veins()[v].contrast[k];
                        ++byContrast[c < 0.07 ? 0 : c < 0.1 ? 1 : 2];
                        if (!analysed(segL, *L) || !analysed(segR, *R)) {
                            ++outside;
                        } else {
                            const bool rl = rough(segL, *L), rr = rough(segR, *R);
                            roughBoth += rl && rr;
                            roughNone += !rl && !rr;
                        }
                    }
                }
            std::printf(
                "projector missed: %d true points, not drawn within 2 px: both centrelines there "
                "%d (drawn 2-4 px away %d), the left's only %d, the right's only %d, both masks "
                "only %d, one mask %d, nothing %d (true contrast < 7 %% %d, 7-10 %% %d, >= 10 %% "
                "%d; outside the analysed hand in a view %d; inside, the Hessian's rough "
                "segmentation in both views %d, in neither %d)\n",
                total, kinds[0], bothNear, kinds[1], kinds[2], kinds[3], kinds[4], kinds[5],
                byContrast[0], byContrast[1], byContrast[2], outside, roughBoth, roughNone);
        }
    }
    // The daemon's 2D overlay (shown whenever the 3D veins are not): the left view's
    // centreline band through the skin at the veins' depth under it, as the daemon draws it
    // while the hand is on its scan, and the left mask through the skin itself, as it was drawn
    // until stop 33.
    if (skin) {
        const auto score = [&](const char* what, const render::PlaneWarp& warp,
                               const cv::Mat1b& source) {
            cv::Mat frame2d(warp.projectorSize, CV_8UC3);
            render::WarpScratch scratch;
            render::drawWarped(warp, source, cv::Scalar(0, 255, 0), scratch, frame2d);
            const auto pf = stereo_test::evaluateProjector(*gt, truth, frame2d);
            std::printf("%s: %d px drawn, within 1 px of the footprint %.4f; true centreline "
                        "drawn within 2 px %.4f\n",
                        what, pf.drawnPixels, pf.drawnWithin1px, pf.centreDrawnWithin2px);
        };
        const auto skinWarp = [&](double belowSkinMm, render::SurfaceWarpStats* stats = nullptr) {
            return render::buildSurfaceWarp(*rig, *skin, 350.0, 8, stats, belowSkinMm);
        };
        cv::Mat1b band;
        render::drawCenterlineBand(resL.graph, bandParams, band);
        render::SurfaceWarpStats atSkinStats;
        if (auto w = skinWarp(overlayDepthMm))
            score("2d overlay", *w, band);
        if (auto w = skinWarp(0.0, &atSkinStats))
            score("2d overlay, the mask at the skin", *w, resL.mask);
        if (std::getenv("OVERLAY_PLANE")) // the plane at the skin's median depth (+ d)
            for (const double d : {0.0, 2.0})
                if (auto w = render::buildPlaneWarp(*rig, atSkinStats.medianDepthMm + d, 1.0))
                    for (const bool useBand : {false, true}) {
                        char what[48];
                        std::snprintf(what, sizeof what, "2d overlay plane +%.0f %s", d,
                                      useBand ? "band" : "mask");
                        score(what, *w, useBand ? band : resL.mask);
                    }
        if (std::getenv("OVERLAY_SWEEP")) // the band's width and depth, for tuning
            for (const double d : {1.0, 1.5, 2.0, 2.5, 3.0}) {
                const auto w = skinWarp(d);
                if (!w)
                    continue;
                for (const double width : {0.4, 0.5, 0.6, 0.7, 0.8}) {
                    render::CenterlineBandParams bp = bandParams;
                    bp.widthScale = width;
                    render::drawCenterlineBand(resL.graph, bp, band);
                    char what[64];
                    std::snprintf(what, sizeof what, "2d overlay sweep width %.1f depth %.1f",
                                  width, d);
                    score(what, *w, band);
                }
            }
    }

    if (priors) {
        const auto& g = recon.geometry();
        std::printf("\nprior                  transfer error median / p95 (rect px)   ms\n");
        const auto report = [&](const char* name, const stereo::TransferModel& m, double took) {
            const auto s = scorePrior(g, m, truth, lv->centrelines, rv->centrelines);
            std::printf("%-22s %8.2f / %8.2f                   %8.2f\n", name, s.median, s.p95,
                        took);
        };
        stereo::PriorParams pp;
        auto t = Clock::now();
        const auto plane = stereo::planePrior(g, pp);
        report("plane (calibration)", plane, msSince(t));
        if (skin) {
            t = Clock::now();
            auto sp = stereo::skinPrior(g, *skin, pp, 1);
            const double a = msSince(t);
            if (sp)
                report("skin plane", *sp, a);
            t = Clock::now();
            auto ss = stereo::skinPrior(g, *skin, pp, 2);
            const double b = msSince(t);
            if (ss)
                report("skin quadratic", *ss, b);
        }
        report("refined (matches)", recon.matches().transfer, 0);
        if (skin) {
            // The per-point skin prior on the true correspondences.
            std::vector<double> e;
            const double fb = g.focal() * g.baseline();
            for (size_t v = 0; v < truth.veins().size(); ++v)
                for (size_t k = 0; k < truth.veins()[v].points.size(); ++k) {
                    if (!truth.visibleInBoth(static_cast<int>(v), static_cast<int>(k)))
                        continue;
                    const auto sp = skin->atPixel(*lv->centrelines[v][k]);
                    if (!sp)
                        continue;
                    const cv::Vec3d vein = sp->point - pp.veinDepthMm * sp->normal;
                    const cv::Point2d a = g.rectify(stereo::Side::Left, *lv->centrelines[v][k]);
                    const cv::Point2d b = g.rectify(stereo::Side::Right, *rv->centrelines[v][k]);
                    e.push_back(std::abs(fb / g.rectifiedDepth(vein) - (a.x - b.x)));
                }
            std::printf("%-22s %8.2f / %8.2f   (%zu points)\n", "skin per point",
                        stereo_test::quantile(e, 0.5), stereo_test::quantile(e, 0.95), e.size());
        }
        // Feature homographies on the fused vein feature image (working resolution).
        const auto fused = [&](const segmentation::Segmenter& s, stereo::FeatureImage& fi) {
            stereo::fuseVeinFeatures(s.features().similarity, s.iuwtImage(), fi.image);
            const int f = s.params().downsample;
            fi.scale = f;
            fi.offset = {s.workRoi().x * f + 0.5 * (f - 1), s.workRoi().y * f + 0.5 * (f - 1)};
        };
        stereo::FeatureImage fl, fr;
        fused(segL, fl);
        fused(segR, fr);
        if (!dump.empty()) {
            fs::create_directories(dump);
            cv::imwrite((fs::path(dump) / "fused_left.png").string(), fl.image);
            cv::imwrite((fs::path(dump) / "fused_right.png").string(), fr.image);
        }
        for (const auto kind :
             {stereo::FeatureKind::Orb, stereo::FeatureKind::Akaze, stereo::FeatureKind::Sift}) {
            auto h = stereo::estimateFeatureHomography(g, kind, fl, fr);
            char name[64];
            if (!h) {
                std::printf("%-22s failed: %s\n", stereo::featureKindName(kind),
                            h.error().message.c_str());
                continue;
            }
            std::snprintf(name, sizeof name, "%s (%d/%d kp, %d in)", stereo::featureKindName(kind),
                          h->leftKeypoints, h->rightKeypoints, h->inliers);
            report(name, h->transfer, h->ms);
            // And full resolution NIR images.
            stereo::FeatureImage nl{*left, 1.0, {0, 0}}, nr{*right, 1.0, {0, 0}};
            auto hn = stereo::estimateFeatureHomography(g, kind, nl, nr);
            if (hn) {
                std::snprintf(name, sizeof name, "%s NIR (%d in)", stereo::featureKindName(kind),
                              hn->inliers);
                report(name, hn->transfer, hn->ms);
            } else {
                std::printf("%s NIR failed: %s\n", stereo::featureKindName(kind),
                            hn.error().message.c_str());
            }
        }
    }

    if (!dump.empty()) {
        fs::create_directories(dump);
        cv::imwrite((fs::path(dump) / "left.png").string(),
                    overlay(*left, resL.graph, lv->centrelines));
        cv::imwrite((fs::path(dump) / "right.png").string(),
                    overlay(*right, resR.graph, rv->centrelines));
        if (!projector.empty()) {
            cv::Mat vis = projector.clone();
            const cv::Mat& foot = gt->projectorVeinMask();
            for (int y = 0; y < vis.rows; ++y)
                for (int x = 0; x < vis.cols; ++x)
                    if (foot.at<uint8_t>(y, x) && vis.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0, 0))
                        vis.at<cv::Vec3b>(y, x) = cv::Vec3b(90, 0, 90);
            cv::imwrite((fs::path(dump) / "projector.png").string(), vis);
        }
        // Matches: left view with each measured match coloured by its reprojection error.
        cv::Mat m;
        cv::cvtColor(*left, m, cv::COLOR_GRAY2BGR);
        const auto& mm = recon.matches().matches;
        for (size_t i = 0; i < mm.size(); ++i) {
            const bool in = recon.inliers()[i];
            const cv::Scalar c =
                !in ? cv::Scalar(0, 0, 255)
                    : (mm[i].measured ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 128, 0));
            cv::circle(m, mm[i].leftPixel, 2, c, -1);
        }
        cv::imwrite((fs::path(dump) / "matches.png").string(), m);
        // Errors: true visible centreline green where reconstructed within 1 mm, red where
        // missed; reconstructed samples blue (< 0.5 mm), yellow (< 1 mm), magenta (beyond).
        cv::Mat e;
        cv::cvtColor(*left, e, cv::COLOR_GRAY2BGR);
        const stereo::Triangulator tri(recon.geometry());
        for (size_t v = 0; v < truth.veins().size(); ++v)
            for (size_t k = 0; k < truth.veins()[v].points.size(); ++k) {
                if (!truth.visibleInBoth(static_cast<int>(v), static_cast<int>(k)))
                    continue;
                bool hit = false;
                for (const auto& s : out.veins.samples)
                    hit = hit || cv::norm(cv::Vec3d(s.position) - truth.veins()[v].points[k]) <= 1;
                cv::circle(e, *lv->centrelines[v][k], 3,
                           hit ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255), -1);
            }
        for (const auto& s : out.veins.samples) {
            const double d = truth.nearest(cv::Vec3d(s.position)).distance;
            const cv::Scalar c = d < 0.5
                                     ? cv::Scalar(255, 0, 0)
                                     : (d < 1 ? cv::Scalar(0, 255, 255) : cv::Scalar(255, 0, 255));
            cv::circle(e, tri.project(stereo::Side::Left, cv::Vec3d(s.position)), 1, c, -1);
        }
        cv::imwrite((fs::path(dump) / "errors.png").string(), e);
    }
    return 0;
}
