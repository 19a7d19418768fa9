// Unit tests of the stereo stages on exact geometry: rectification, transfer models,
// triangulation, the spline, and the whole matcher on simulated hands whose true centrelines
// are projected into both views (no rendering: tests/stereo/synthetic_hand.h). Fast.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "pipeline/stereo/smoothing_spline.h"
#include "pipeline/stereo/stereo_geometry.h"
#include "pipeline/stereo/transfer_model.h"
#include "pipeline/stereo/transfer_prior.h"
#include "pipeline/stereo/triangulator.h"
#include "pipeline/stereo/vein_reconstructor.h"
#include "tests/stereo/stereo_metrics.h"
#include "tests/stereo/synthetic_hand.h"
#include "tests/stereo/truth_graphs.h"

namespace vl::stereo {
namespace {

// A rig like the device's: 100 mm baseline, converging 350 mm away, with lens distortion.
geometry::Rig testRig() {
    geometry::Rig rig;
    rig.left.K = cv::Matx33d(2300, 0, 645, 0, 2302, 508, 0, 0, 1);
    rig.left.dist = {-0.12, 0.1, 4e-4, -3e-4, 0.02};
    rig.left.size = {1280, 1024};
    rig.right.K = cv::Matx33d(2310, 0, 632, 0, 2309, 515, 0, 0, 1);
    rig.right.dist = {-0.1, 0.08, -2e-4, 3e-4, -0.01};
    rig.right.size = {1280, 1024};
    const double angle = std::atan2(100.0, 350.0); // toe-in: the axes meet 350 mm away
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(0.004, angle, 0.003), R);
    rig.leftToRight.R = R;
    rig.leftToRight.t = -(R * cv::Vec3d(100, 1.5, -2));
    return rig;
}

TEST(StereoGeometry, UndistortionInvertsTheLensModel) {
    const geometry::Rig rig = testRig();
    for (double x = -0.3; x <= 0.3; x += 0.05)
        for (double y = -0.25; y <= 0.25; y += 0.05) {
            const cv::Point2d px = rig.left.project({x, y, 1.0});
            const cv::Point2d n = undistortPixel(rig.left, px);
            EXPECT_NEAR(n.x, x, 1e-10);
            EXPECT_NEAR(n.y, y, 1e-10);
        }
}

TEST(StereoGeometry, CorrespondingPointsShareTheirRectifiedRow) {
    const geometry::Rig rig = testRig();
    const StereoGeometry g(rig);
    EXPECT_NEAR(g.baseline(), cv::norm(cv::Vec3d(100, 1.5, -2)), 1e-9);
    EXPECT_NEAR(g.convergencePoint()[2], 350, 25);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-40, 40), z(300, 400);
    for (int i = 0; i < 200; ++i) {
        const cv::Vec3d X(u(rng), u(rng), z(rng));
        const cv::Point2d l = rig.left.project(X);
        const cv::Point2d r = rig.right.project(rig.leftToRight.apply(X));
        const cv::Point2d rl = g.rectify(Side::Left, l), rr = g.rectify(Side::Right, r);
        EXPECT_NEAR(rl.y, rr.y, 1e-6);
        const cv::Vec3d back = g.pointFromDisparity(rl, rl.x - rr.x);
        EXPECT_LT(cv::norm(back - X), 1e-6);
        EXPECT_LT(cv::norm(g.rectifiedToPixel(Side::Right, rr) - r), 1e-6);
        cv::Point2d pr;
        ASSERT_TRUE(g.projectRectified(Side::Right, X, pr));
        EXPECT_LT(cv::norm(pr - rr), 1e-6);
    }
}

TEST(TransferModel, APlaneIsAnAffineDisparity) {
    const geometry::Rig rig = testRig();
    const StereoGeometry g(rig);
    const cv::Vec3d n = cv::normalize(cv::Vec3d(0.2, -0.1, 1.0));
    const double c = 340;
    const TransferModel m = TransferModel::plane(n, c, g.focal(), g.baseline());
    ASSERT_TRUE(m.valid());
    for (double x = -200; x <= 200; x += 50)
        for (double y = -150; y <= 150; y += 50) {
            // The rectified-frame point of the plane seen at (x, y).
            const cv::Vec3d ray(x / g.focal(), y / g.focal(), 1.0);
            const double t = c / n.dot(ray);
            const double d = g.focal() * g.baseline() / (t * ray[2]);
            EXPECT_NEAR(m.disparityAt({x, y}), d, 1e-6);
        }
}

TEST(TransferModel, RobustFitIgnoresOutliers) {
    std::vector<cv::Point2d> p;
    std::vector<double> d;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-500, 500);
    std::normal_distribution<double> noise(0, 0.3);
    for (int i = 0; i < 400; ++i) {
        const cv::Point2d q(u(rng), u(rng));
        p.push_back(q);
        const double x = q.x / TransferModel::kScale, y = q.y / TransferModel::kScale;
        double v = 650 + 20 * x - 8 * y + 15 * x * x + 4 * x * y - 6 * y * y + noise(rng);
        if (i % 5 == 0)
            v += 40; // another vein's crossing
        d.push_back(v);
    }
    std::vector<double> w(p.size());
    double sigma = 0;
    const TransferModel m = fitDisparitySurface(p, d, 2, 4, w, &sigma);
    ASSERT_TRUE(m.valid());
    EXPECT_NEAR(m.coefficients()[0], 650, 0.2);
    EXPECT_NEAR(m.coefficients()[1], 20, 0.5);
    EXPECT_NEAR(m.coefficients()[3], 15, 1.0);
    EXPECT_LT(sigma, 0.5);
}

TEST(Triangulator, RecoversPointsAndRefinesTheLinearEstimate) {
    const geometry::Rig rig = testRig();
    const StereoGeometry g(rig);
    const Triangulator tri(g);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-40, 40), z(300, 400);
    std::normal_distribution<double> noise(0, 0.3);
    double linearErr = 0, refinedErr = 0;
    for (int i = 0; i < 200; ++i) {
        const cv::Vec3d X(u(rng), u(rng), z(rng));
        const cv::Point2d l = rig.left.project(X);
        const cv::Point2d r = rig.right.project(rig.leftToRight.apply(X));
        const Triangulation exact =
            tri.triangulate(g.normalize(Side::Left, l), g.normalize(Side::Right, r), l, r);
        ASSERT_TRUE(exact.valid);
        EXPECT_LT(cv::norm(exact.point - X), 1e-6);
        // With noise, the refinement minimises the pixel error the DLT only approximates.
        const cv::Point2d ln(l.x + noise(rng), l.y + noise(rng)),
            rn(r.x + noise(rng), r.y + noise(rng));
        const cv::Vec3d lin = tri.linear(g.normalize(Side::Left, ln), g.normalize(Side::Right, rn));
        const Triangulation t =
            tri.triangulate(g.normalize(Side::Left, ln), g.normalize(Side::Right, rn), ln, rn);
        const auto pixelErr = [&](const cv::Vec3d& P) {
            return cv::norm(tri.project(Side::Left, P) - ln) +
                   cv::norm(tri.project(Side::Right, P) - rn);
        };
        linearErr += pixelErr(lin);
        refinedErr += pixelErr(t.point);
    }
    EXPECT_LE(refinedErr, linearErr + 1e-9);
}

TEST(SmoothingSpline, ReproducesACubicAndSmoothsNoise) {
    std::vector<double> t, v, w;
    for (int i = 0; i <= 100; ++i) {
        const double x = i * 0.1;
        t.push_back(x);
        v.push_back(0.5 * x * x * x - 2 * x * x + x + 3);
        w.push_back(1.0);
    }
    SmoothingSpline s;
    ASSERT_TRUE(s.fit(t, v, 1, w, 0, 10, 5, 0.0));
    for (double x = 0; x <= 10; x += 0.37) {
        double y = 0, dy = 0;
        s.evaluate(x, &y, &dy);
        EXPECT_NEAR(y, 0.5 * x * x * x - 2 * x * x + x + 3, 1e-4);
        EXPECT_NEAR(dy, 1.5 * x * x - 4 * x + 1, 1e-3);
    }
    // Gaps are bridged smoothly: no data between 4 and 6.
    std::vector<double> t2, v2, w2;
    for (size_t i = 0; i < t.size(); ++i)
        if (t[i] < 4 || t[i] > 6) {
            t2.push_back(t[i]);
            v2.push_back(2 * t[i]);
            w2.push_back(1);
        }
    ASSERT_TRUE(s.fit(t2, v2, 1, w2, 0, 10, 10, 0.01));
    double y = 0;
    s.evaluate(5, &y);
    EXPECT_NEAR(y, 10, 1e-3);
}

// The whole reconstruction on a simulated hand's true centrelines.
class OracleHand : public testing::TestWithParam<int> {};

// One reconstruction of the oracle hand's graphs under its skin, with or without the depth
// prior, scored against the truth.
stereo_test::AccuracyFigures reconstructAndScore(const stereo_test::SyntheticHand& hand,
                                                 const segmentation::CenterlineGraph& left,
                                                 const segmentation::CenterlineGraph& right,
                                                 bool depthPrior, bool* hasDepth = nullptr) {
    StereoParams params;
    if (!depthPrior)
        params.match.depthPriorConditioning = 0;
    VeinReconstructor recon(hand.rig, params);
    recon.setSkin(hand.skin);
    VeinFrame out;
    EXPECT_TRUE(recon.reconstruct({&left, &right}, out).ok());
    if (hasDepth)
        *hasDepth = out.veins.hasDepth;
    const stereo_test::TruthIndex truth(hand.veins, hand.left, hand.right);
    return stereo_test::evaluate(truth, out.veins, &recon);
}

TEST_P(OracleHand, ReconstructsEveryVeinSeenByBothViews) {
    const stereo_test::SyntheticHand hand = stereo_test::makeSyntheticHand(GetParam());
    stereo_test::OracleNoise noise;
    noise.positionPx = 0.15;
    noise.seed = static_cast<uint64_t>(GetParam());
    const auto left = stereo_test::graphFromTruth(hand.veins, hand.left, hand.rig.left, {}, noise);
    noise.seed += 100;
    const auto right = stereo_test::graphFromTruth(hand.veins, hand.right, hand.rig.right,
                                                   hand.rig.leftToRight, noise);
    ASSERT_FALSE(left.branches.empty());
    for (const bool prior : {false, true}) {
        SCOPED_TRACE(prior ? "with the depth prior" : "without the depth prior");
        bool hasDepth = false;
        const auto f = reconstructAndScore(hand, left, right, prior, &hasDepth);
        // The depth prior is set for the segmentation's centrelines, a pixel or so off; on
        // centrelines this exact it pulls veins deeper or shallower than the frame's median
        // towards it: 0.13-0.15 -> 0.20-0.24 mm on the rendered seeds 1-3 (stereo_eval
        // --oracle 0.15).
        EXPECT_LT(f.medianMm, prior ? 0.35 : 0.3);
        EXPECT_LT(f.p95Mm, 1.0);
        EXPECT_GT(f.within1mm, 0.95);
        // 0.96 / 0.90 / 0.93 for seeds 1-3 on x86-64; aarch64 draws a slightly different scene
        // from the same seed (its floating point rounds differently), where seed 1 gives 0.799
        // with the depth gates of 2026-12-21 (its rendered capture: 0.817 -> 0.881 with them,
        // stereo_eval --oracle 0.15).
        EXPECT_GT(f.completeness, 0.78);
        EXPECT_LT(f.radiusMedianErrMm, 0.1);
        EXPECT_LT(f.depthMedianErrMm, 0.4);
        EXPECT_GT(f.reprojWithin1px, 0.95);
        EXPECT_TRUE(hasDepth);
    }
}

// Centrelines as far off as the segmentation's (a pixel, smoothed along the vein, independent
// in the two views): where a vein runs near its epipolar line that is millimetres of depth, and
// the depth prior (MatchParams::depthPriorConditioning) holds such stretches near the depth the
// frame's well-conditioned crossings measure.
TEST_P(OracleHand, TheDepthPriorHoldsCentrelinesAsRoughAsTheSegmentationsNearTheVeins) {
    const stereo_test::SyntheticHand hand = stereo_test::makeSyntheticHand(GetParam());
    double within[2] = {0, 0}, median[2] = {0, 0};
    constexpr int kNoiseSeeds = 4;
    for (int n = 0; n < kNoiseSeeds; ++n) {
        stereo_test::OracleNoise noise;
        noise.positionPx = 1.0;
        noise.seed = static_cast<uint64_t>(GetParam() * 10 + n);
        const auto left =
            stereo_test::graphFromTruth(hand.veins, hand.left, hand.rig.left, {}, noise);
        noise.seed += 1000;
        const auto right = stereo_test::graphFromTruth(hand.veins, hand.right, hand.rig.right,
                                                       hand.rig.leftToRight, noise);
        for (const int prior : {0, 1}) {
            const auto f = reconstructAndScore(hand, left, right, prior != 0);
            within[prior] += f.within1mm / kNoiseSeeds;
            median[prior] += f.medianMm / kNoiseSeeds;
        }
    }
    // Seeds 1-3: within 1 mm 0.796 / 0.886 / 0.723 -> 0.866 / 0.922 / 0.755, median 0.62 / 0.44
    // / 0.63 -> 0.46 / 0.38 / 0.63 mm.
    EXPECT_GT(within[1], within[0] + 0.02);
    EXPECT_LT(median[1], median[0] + 0.02);
}

TEST_P(OracleHand, AVeinSeenInOneViewOnlyIsNotReconstructed) {
    const stereo_test::SyntheticHand hand = stereo_test::makeSyntheticHand(GetParam());
    // The longest vein is left out of the right view.
    size_t longest = 0;
    for (size_t v = 1; v < hand.veins.size(); ++v)
        if (hand.veins[v].points.size() > hand.veins[longest].points.size())
            longest = v;
    const int hidden = hand.veins[longest].id;
    const auto left = stereo_test::graphFromTruth(hand.veins, hand.left, hand.rig.left, {});
    const auto right = stereo_test::graphFromTruth(hand.veins, hand.right, hand.rig.right,
                                                   hand.rig.leftToRight, {}, {hidden});
    for (const bool withSkin : {true, false}) {
        VeinReconstructor recon(hand.rig);
        recon.setSkin(withSkin ? hand.skin : nullptr);
        VeinFrame out;
        ASSERT_TRUE(recon.reconstruct({&left, &right}, out).ok());
        // Nothing within 1 mm of the hidden vein unless it is as near another, visible one.
        std::vector<sim::TrueVein> others, only;
        for (const auto& v : hand.veins)
            (v.id == hidden ? only : others).push_back(v);
        const stereo_test::TruthIndex truthOthers(others, {}, {});
        const stereo_test::TruthIndex truthHidden(only, {}, {});
        int onHidden = 0, total = 0, nearTruth = 0;
        const stereo_test::TruthIndex all(hand.veins, hand.left, hand.right);
        for (const auto& s : out.veins.samples) {
            ++total;
            const double dh = truthHidden.nearest(cv::Vec3d(s.position)).distance;
            const double dothers = truthOthers.nearest(cv::Vec3d(s.position)).distance;
            onHidden += dh < 1.0 && dothers > 2.0;
            nearTruth += all.nearest(cv::Vec3d(s.position)).distance <= 1.0;
        }
        EXPECT_LE(onHidden, total / 50) << "skin " << withSkin << ": " << onHidden << " of "
                                        << total << " samples on the vein the right view lacks";
        // With the skin, what the issue asks. Without it (no scan yet) long stretches along the
        // epipolar lines are bridged by a linear disparity instead of following the skin, and
        // branch ends meeting another vein drift: 94-97 % on these hands.
        EXPECT_GE(nearTruth, total * (withSkin ? 98 : 93) / 100) << "skin " << withSkin;
    }
}

// A branch too faint for one view to call a vein is reconstructed only where its crossings
// measure depth: with every left branch marked faint, the veins whose crossings run near the
// epipolar lines go, the others stay.
TEST_P(OracleHand, AFaintBranchStandsOnlyWhereItsCrossingsMeasureDepth) {
    const stereo_test::SyntheticHand hand = stereo_test::makeSyntheticHand(GetParam());
    auto left = stereo_test::graphFromTruth(hand.veins, hand.left, hand.rig.left, {});
    const auto right = stereo_test::graphFromTruth(hand.veins, hand.right, hand.rig.right,
                                                   hand.rig.leftToRight, {});
    VeinReconstructor plain(hand.rig);
    plain.setSkin(hand.skin);
    VeinFrame base;
    ASSERT_TRUE(plain.reconstruct({&left, &right}, base).ok());
    EXPECT_EQ(base.report.match.faintRuns, 0);
    // Each vein's median conditioning over its measured matches.
    std::vector<int32_t> wellConditioned, alongEpipolar;
    for (size_t v = 0; v < base.veins.veins.size(); ++v) {
        std::vector<double> c;
        for (size_t i = 0; i < plain.matches().matches.size(); ++i)
            if (plain.veinOfMatch()[i] == static_cast<int32_t>(v) &&
                plain.matches().matches[i].measured)
                c.push_back(plain.matches().matches[i].conditioning);
        const double median = stereo_test::quantile(c, 0.5);
        if (median >= 0.6)
            wellConditioned.push_back(base.veins.veins[v].leftBranch);
        else if (median < 0.4)
            alongEpipolar.push_back(base.veins.veins[v].leftBranch);
    }
    ASSERT_FALSE(wellConditioned.empty());
    for (auto& b : left.branches)
        b.faint = true;
    VeinReconstructor gated(hand.rig);
    gated.setSkin(hand.skin);
    VeinFrame out;
    ASSERT_TRUE(gated.reconstruct({&left, &right}, out).ok());
    std::vector<int32_t> kept;
    for (const VeinCurve& v : out.veins.veins)
        kept.push_back(v.leftBranch);
    const auto has = [&](int32_t b) {
        return std::find(kept.begin(), kept.end(), b) != kept.end();
    };
    for (const int32_t b : wellConditioned)
        EXPECT_TRUE(has(b)) << "left branch " << b << " crosses its epipolar lines well";
    for (const int32_t b : alongEpipolar)
        EXPECT_FALSE(has(b)) << "left branch " << b << " runs along its epipolar lines";
    EXPECT_GE(out.report.match.faintRuns, static_cast<int>(alongEpipolar.size()));

    // The matcher's own contrast test counts a branch the segmenter kept (its gate lower
    // once the skin's shading is out) as faint as well: unflagged branches of low contrast
    // go the same way; with the test off they stay.
    for (auto& b : left.branches)
        b.faint = false;
    for (auto& q : left.points)
        q.contrast = 0.01f;
    VeinReconstructor byContrast(hand.rig);
    byContrast.setSkin(hand.skin);
    VeinFrame low;
    ASSERT_TRUE(byContrast.reconstruct({&left, &right}, low).ok());
    EXPECT_EQ(low.report.match.faintRuns, out.report.match.faintRuns);
    EXPECT_EQ(low.veins.veins.size(), out.veins.veins.size());
    StereoParams noTest;
    noTest.match.faintBranchContrast = 0;
    VeinReconstructor flagOnly(hand.rig, noTest);
    flagOnly.setSkin(hand.skin);
    VeinFrame all;
    ASSERT_TRUE(flagOnly.reconstruct({&left, &right}, all).ok());
    EXPECT_EQ(all.report.match.faintRuns, 0);
    EXPECT_EQ(all.veins.veins.size(), base.veins.veins.size());
}

// The oracle hand's graphs with the longest stretch of a left branch along its epipolar lines
// (next to at least 40 points that cross them) split off as a branch of its own, meeting the
// rest at nodes; the true vein it lies on; and the right graph without that stretch.
struct AlongEpipolarStretch {
    stereo_test::SyntheticHand hand;
    segmentation::CenterlineGraph left, right, rightWithout;
    int32_t branch = -1;
    uint32_t points = 0;
    size_t vein = 0;
};

void splitOffAlongEpipolarStretch(int seed, AlongEpipolarStretch& out) {
    out.hand = stereo_test::makeSyntheticHand(seed);
    const stereo_test::SyntheticHand& hand = out.hand;
    auto& left = out.left;
    left = stereo_test::graphFromTruth(hand.veins, hand.left, hand.rig.left, {});
    const auto& right = out.right;
    out.right = stereo_test::graphFromTruth(hand.veins, hand.right, hand.rig.right,
                                            hand.rig.leftToRight, {});
    // The longest stretch of a branch along the epipolar lines (rectified rows), next to at
    // least 40 points that cross them (enough for a run).
    const StereoGeometry geometry(hand.rig);
    const double sinMin = std::sin(MatchParams{}.minEpipolarAngleDeg * std::numbers::pi / 180);
    const auto along = [&](uint32_t i) {
        const auto& q = left.points;
        const uint32_t a = i > 0 ? i - 1 : i, z = i + 1 < q.size() ? i + 1 : i;
        const cv::Point2d d = geometry.rectify(Side::Left, cv::Point2d(q[z].position)) -
                              geometry.rectify(Side::Left, cv::Point2d(q[a].position));
        return std::abs(d.y) < sinMin * std::hypot(d.x, d.y);
    };
    size_t bestBranch = 0;
    uint32_t bestFrom = 0, bestTo = 0; // [from, to) in the graph's points
    for (size_t b = 0; b < left.branches.size(); ++b) {
        const auto& br = left.branches[b];
        const uint32_t end = br.firstPoint + br.pointCount;
        for (uint32_t i = br.firstPoint; i < end;) {
            uint32_t j = i;
            while (j < end && along(j))
                ++j;
            if (j - i > bestTo - bestFrom && std::max(i - br.firstPoint, end - j) >= 40) {
                bestBranch = b;
                bestFrom = i;
                bestTo = j;
            }
            i = j + 1;
        }
    }
    ASSERT_GE(bestTo - bestFrom, 15u) << "no branch runs along its epipolar lines for 30 px";
    // Split the branch around it: the stretch becomes a branch of its own, meeting the rest at
    // nodes. Returns the new branch [cut, end of b).
    const auto split = [&](size_t b, uint32_t cut) {
        segmentation::CenterlineBranch& head = left.branches[b];
        segmentation::CenterlineBranch tail = head;
        segmentation::CenterlineNode joint;
        joint.position = left.points[cut].position;
        joint.kind = segmentation::NodeKind::Joint;
        joint.degree = 2;
        const int32_t node = static_cast<int32_t>(left.nodes.size());
        left.nodes.push_back(joint);
        tail.firstPoint = cut;
        tail.pointCount = head.firstPoint + head.pointCount - cut;
        tail.startNode = node;
        head.pointCount = cut - head.firstPoint;
        head.endNode = node;
        left.branches.push_back(tail);
        return left.branches.size() - 1;
    };
    const uint32_t branchEnd =
        left.branches[bestBranch].firstPoint + left.branches[bestBranch].pointCount;
    if (bestTo < branchEnd)
        split(bestBranch, bestTo);
    const int32_t stretchBranch = static_cast<int32_t>(
        bestFrom > left.branches[bestBranch].firstPoint ? split(bestBranch, bestFrom) : bestBranch);
    const auto& stretch = left.branches[static_cast<size_t>(stretchBranch)];
    const uint32_t stretchPoints = stretch.pointCount;
    // Which true vein it is: the nearest to its middle point.
    const cv::Point2d middle(left.points[stretch.firstPoint + stretch.pointCount / 2].position);
    size_t vein = 0;
    double nearest = 1e9;
    for (size_t v = 0; v < hand.left.size(); ++v)
        for (const auto& q : hand.left[v])
            if (q && cv::norm(*q - middle) < nearest) {
                nearest = cv::norm(*q - middle);
                vein = v;
            }
    out.branch = stretchBranch;
    out.points = stretchPoints;
    out.vein = vein;
    // The right view without that stretch (its run on the rest of the vein stays): the right
    // branches rebuilt around the points within 2 px of where the stretch's true points lie.
    std::vector<cv::Point2d> hiddenAt;
    for (size_t k = 0; k < hand.left[vein].size(); ++k) {
        if (!hand.left[vein][k] || !hand.right[vein][k])
            continue;
        for (uint32_t i = stretch.firstPoint; i < stretch.firstPoint + stretchPoints; ++i)
            if (cv::norm(*hand.left[vein][k] - cv::Point2d(left.points[i].position)) < 1.5) {
                hiddenAt.push_back(*hand.right[vein][k]);
                break;
            }
    }
    ASSERT_FALSE(hiddenAt.empty());
    segmentation::CenterlineGraph& rightWithout = out.rightWithout;
    rightWithout = right;
    rightWithout.branches.clear();
    for (const auto& br : right.branches) {
        uint32_t i = br.firstPoint;
        const uint32_t end = br.firstPoint + br.pointCount;
        const auto inHole = [&](uint32_t k) {
            for (const auto& h : hiddenAt)
                if (cv::norm(h - cv::Point2d(right.points[k].position)) < 2.0)
                    return true;
            return false;
        };
        while (i < end) {
            while (i < end && inHole(i))
                ++i;
            uint32_t j = i;
            while (j < end && !inHole(j))
                ++j;
            if (j - i >= 2) {
                segmentation::CenterlineBranch piece = br;
                piece.firstPoint = i;
                piece.pointCount = j - i;
                rightWithout.branches.push_back(piece);
            }
            i = j;
        }
    }
    const auto pointsOnBranches = [](const segmentation::CenterlineGraph& g) {
        uint32_t n = 0;
        for (const auto& br : g.branches)
            n += br.pointCount;
        return n;
    };
    ASSERT_LT(pointsOnBranches(rightWithout), pointsOnBranches(right)) << "no hole cut";
}

// A branch that leaves a node along its epipolar lines has no crossing to measure its depth
// by. Where a run ends at that node, the branch is reconstructed at the frame's vein depth over
// the stretch the right view shows (MatchParams::maxNodeExtendPx); not where the right view
// lacks the vein, not with the extension off, not when the branch is faint (also with the
// faint-run rule off, whose flags the extension reads).
TEST_P(OracleHand, ABranchAlongItsEpipolarLinesContinuesFromTheNodeWhereARunEnds) {
    AlongEpipolarStretch st;
    ASSERT_NO_FATAL_FAILURE(splitOffAlongEpipolarStretch(GetParam(), st));
    const stereo_test::SyntheticHand& hand = st.hand;
    auto& left = st.left;
    const auto& right = st.right;
    const auto& rightWithout = st.rightWithout;
    const int32_t stretchBranch = st.branch;
    const uint32_t stretchPoints = st.points;
    const auto reconstructOn = [&](const segmentation::CenterlineGraph& l,
                                   const segmentation::CenterlineGraph& r, double extendPx,
                                   VeinFrame& out, bool faintRuleOff = false) {
        StereoParams params;
        params.match.maxNodeExtendPx = extendPx;
        if (faintRuleOff)
            params.match.faintMinConditioning = 0;
        VeinReconstructor recon(hand.rig, params);
        recon.setSkin(hand.skin);
        EXPECT_TRUE(recon.reconstruct({&l, &r}, out).ok());
        for (size_t v = 0; v < out.veins.veins.size(); ++v)
            if (out.veins.veins[v].leftBranch == stretchBranch)
                return static_cast<int>(v);
        return -1;
    };
    VeinFrame on, off, hidden, faint;
    const int extended = reconstructOn(left, right, MatchParams{}.maxNodeExtendPx, on);
    ASSERT_GE(extended, 0) << "the stretch of " << stretchPoints << " points is not reconstructed";
    EXPECT_GE(on.report.match.nodeExtensions, 1);
    // Where it lies: at the frame's vein depth rather than its own, so off along the rays by
    // as much as the vein dives or rises from the others (seed 3: the frame's 3 mm for a vein
    // 3.7-4.4 mm deep, 0.9-1.4 mm off), and on the vein in the images.
    const stereo_test::TruthIndex truth(hand.veins, hand.left, hand.right);
    int onVein = 0, samples = 0;
    for (const VeinSample& smp :
         on.veins.samplesOf(on.veins.veins[static_cast<size_t>(extended)])) {
        const auto n = truth.nearest(cv::Vec3d(smp.position));
        ++samples;
        onVein += n.distance < 1.5;
    }
    EXPECT_GE(onVein, samples * 9 / 10)
        << onVein << " of " << samples << " samples within 1.5 mm of a true vein";
    EXPECT_LT(reconstructOn(left, right, 0.0, off), 0) << "the extension is off";
    EXPECT_LT(reconstructOn(left, rightWithout, MatchParams{}.maxNodeExtendPx, hidden), 0)
        << "the right view lacks the stretch";
    left.branches[static_cast<size_t>(stretchBranch)].faint = true;
    EXPECT_LT(reconstructOn(left, right, MatchParams{}.maxNodeExtendPx, faint), 0)
        << "the branch is faint";
    VeinFrame faintRuleOff;
    EXPECT_LT(reconstructOn(left, right, MatchParams{}.maxNodeExtendPx, faintRuleOff, true), 0)
        << "the branch is faint, the faint-run rule off";
}

// The same stretch with the node extension off: no crossing measures its depth, so it is no 3D
// vein; but the left view sees it and the right view shows it where it would be at the frame's
// vein depth, so it is placed there (VeinFrame::unmeasured, MatchParams::unmeasuredMinPx) and
// lands on the vein in both images. Not where the right view lacks it, not on a branch the
// segmenter calls faint, not fainter or darker than a vein, not with the placement off.
TEST_P(OracleHand, AStretchNoCrossingMeasuresIsPlacedWhereBothViewsSeeItNotAsA3DVein) {
    AlongEpipolarStretch st;
    ASSERT_NO_FATAL_FAILURE(splitOffAlongEpipolarStretch(GetParam(), st));
    const stereo_test::SyntheticHand& hand = st.hand;
    // The oracle's points carry contrast 1; the stretch gets a vein's (and a silhouette's below).
    const auto withContrast = [&](float contrast) {
        auto g = st.left;
        const auto& br = g.branches[static_cast<size_t>(st.branch)];
        for (uint32_t i = br.firstPoint; i < br.firstPoint + br.pointCount; ++i)
            g.points[i].contrast = contrast;
        return g;
    };
    const auto veinLeft = withContrast(0.08f);
    const auto placedOn = [&](const segmentation::CenterlineGraph& l,
                              const segmentation::CenterlineGraph& r, double minPx,
                              VeinFrame& out) {
        StereoParams params;
        params.match.maxNodeExtendPx = 0;
        params.match.unmeasuredMinPx = minPx;
        VeinReconstructor recon(hand.rig, params);
        recon.setSkin(hand.skin);
        EXPECT_TRUE(recon.reconstruct({&l, &r}, out).ok());
        for (const VeinCurve& v : out.veins.veins)
            EXPECT_NE(v.leftBranch, st.branch) << "no crossing measures the stretch";
        for (size_t v = 0; v < out.unmeasured.veins.size(); ++v)
            if (out.unmeasured.veins[v].leftBranch == st.branch)
                return static_cast<int>(v);
        return -1;
    };
    VeinFrame placed, off, hidden, dark, faint;
    const int v = placedOn(veinLeft, st.right, MatchParams{}.unmeasuredMinPx, placed);
    ASSERT_GE(v, 0) << "the stretch of " << st.points << " points is not placed";
    EXPECT_FALSE(placed.unmeasured.hasDepth);
    EXPECT_GE(placed.report.match.unmeasuredRuns, 1);
    // Distance from a pixel to the true vein's centreline in one view.
    const auto offVein = [&](const sim::ViewCentrelines& view, cv::Point2d p) {
        double best = 1e9;
        const auto& line = view[st.vein];
        for (size_t k = 1; k < line.size(); ++k) {
            if (!line[k - 1] || !line[k])
                continue;
            const cv::Point2d a = *line[k - 1], d = *line[k] - a;
            const double t = std::clamp((p - a).dot(d) / std::max(1e-12, d.dot(d)), 0.0, 1.0);
            best = std::min(best, cv::norm(p - (a + t * d)));
        }
        return best;
    };
    int onBoth = 0, samples = 0;
    for (const VeinSample& smp :
         placed.unmeasured.samplesOf(placed.unmeasured.veins[static_cast<size_t>(v)])) {
        const cv::Vec3d x(smp.position);
        EXPECT_FALSE(smp.depthMm == smp.depthMm) << "its depth is not measured";
        ++samples;
        onBoth += offVein(hand.left, hand.rig.left.project(x)) < 1.5 &&
                  offVein(hand.right, hand.rig.right.project(hand.rig.leftToRight.apply(x))) < 2.0;
    }
    EXPECT_GE(onBoth, samples * 9 / 10)
        << onBoth << " of " << samples << " samples on the vein in both views";
    EXPECT_LT(placedOn(veinLeft, st.right, 0.0, off), 0) << "the placement is off";
    EXPECT_TRUE(off.unmeasured.veins.empty());
    EXPECT_LT(placedOn(veinLeft, st.rightWithout, MatchParams{}.unmeasuredMinPx, hidden), 0)
        << "the right view lacks the stretch";
    EXPECT_LT(placedOn(withContrast(0.5f), st.right, MatchParams{}.unmeasuredMinPx, dark), 0)
        << "darker than any vein (the hand's silhouette)";
    auto faintLeft = veinLeft;
    faintLeft.branches[static_cast<size_t>(st.branch)].faint = true;
    EXPECT_LT(placedOn(faintLeft, st.right, MatchParams{}.unmeasuredMinPx, faint), 0)
        << "the branch is faint";
    // A deep vein's contrast, below the runs' faint_branch_contrast but on a branch the
    // segmenter kept: placed; below unmeasured_min_contrast: not.
    const MatchParams defaults;
    ASSERT_LT(defaults.unmeasuredMinContrast + 0.005, defaults.faintBranchContrast);
    VeinFrame deep, fainter;
    const auto deepContrast =
        static_cast<float>(0.5 * (defaults.unmeasuredMinContrast + defaults.faintBranchContrast));
    EXPECT_GE(placedOn(withContrast(deepContrast), st.right, defaults.unmeasuredMinPx, deep), 0)
        << "a stretch of contrast " << deepContrast;
    EXPECT_LT(placedOn(withContrast(static_cast<float>(defaults.unmeasuredMinContrast) - 0.005f),
                       st.right, defaults.unmeasuredMinPx, fainter),
              0)
        << "fainter than unmeasured_min_contrast";
}

// A fitted vein lying less deep than FitParams::minVeinDepthMm is dropped with its matches: set
// between the true veins' depths, the gate keeps the deeper ones, intact and contiguous.
TEST_P(OracleHand, VeinsShallowerThanTheDepthGateAreDroppedWithTheirMatches) {
    const stereo_test::SyntheticHand hand = stereo_test::makeSyntheticHand(GetParam());
    const auto left = stereo_test::graphFromTruth(hand.veins, hand.left, hand.rig.left, {});
    const auto right = stereo_test::graphFromTruth(hand.veins, hand.right, hand.rig.right,
                                                   hand.rig.leftToRight, {});
    const auto medianDepth = [](const VeinSet& set, const VeinCurve& v) {
        std::vector<float> d;
        for (const VeinSample& s : set.samplesOf(v))
            d.push_back(s.depthMm);
        std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
        return d[d.size() / 2];
    };
    StereoParams params;
    params.fit.minVeinDepthMm = 0;
    params.match.depthPriorConditioning = 0; // the fitted depths are the measured ones
    VeinReconstructor all(hand.rig, params);
    all.setSkin(hand.skin);
    VeinFrame base;
    ASSERT_TRUE(all.reconstruct({&left, &right}, base).ok());
    ASSERT_GE(base.veins.veins.size(), 2u);
    EXPECT_EQ(base.report.shallowVeins, 0);
    std::vector<float> depths;
    for (const VeinCurve& v : base.veins.veins)
        depths.push_back(medianDepth(base.veins, v));
    std::sort(depths.begin(), depths.end());
    // In the first gap of the sorted depths: at least one vein goes, at least one stays.
    const size_t k =
        static_cast<size_t>(std::adjacent_find(depths.begin(), depths.end(),
                                               [](float a, float b) { return b > a + 0.05f; }) -
                            depths.begin());
    ASSERT_LT(k + 1, depths.size()) << "the veins lie alike deep";
    params.fit.minVeinDepthMm = 0.5 * (depths[k] + depths[k + 1]);
    VeinReconstructor gated(hand.rig, params);
    gated.setSkin(hand.skin);
    VeinFrame out;
    ASSERT_TRUE(gated.reconstruct({&left, &right}, out).ok());
    const auto expectedDropped = static_cast<int>(k + 1);
    EXPECT_EQ(out.report.shallowVeins, expectedDropped);
    ASSERT_EQ(out.veins.veins.size(), base.veins.veins.size() - k - 1);
    uint32_t next = 0;
    for (const VeinCurve& v : out.veins.veins) {
        EXPECT_EQ(v.first, next) << "the kept samples are contiguous";
        next += v.count;
        EXPECT_GE(medianDepth(out.veins, v), params.fit.minVeinDepthMm);
    }
    EXPECT_EQ(next, out.veins.samples.size());
    // The dropped veins' matches are no inliers (so not tracked); the rest point at kept veins.
    int pairs = 0;
    for (size_t i = 0; i < gated.inliers().size(); ++i) {
        const int32_t v = gated.veinOfMatch()[i];
        EXPECT_EQ(gated.inliers()[i] != 0, v >= 0) << i;
        EXPECT_LT(v, static_cast<int32_t>(out.veins.veins.size()));
        pairs += gated.inliers()[i] && gated.matches().matches[i].measured ? 1 : 0;
    }
    EXPECT_EQ(out.report.pairs, pairs);
    EXPECT_LT(out.report.pairs, base.report.pairs);

    // A prior strong enough to put every vein at the frame's depth: the gate still judges the
    // depth the cameras measured and drops the same veins.
    params.match.depthPriorConditioning = 10;
    VeinReconstructor pulled(hand.rig, params);
    pulled.setSkin(hand.skin);
    VeinFrame withPrior;
    ASSERT_TRUE(pulled.reconstruct({&left, &right}, withPrior).ok());
    EXPECT_EQ(withPrior.report.shallowVeins, expectedDropped);
    std::vector<int32_t> kept, keptWithPrior;
    for (const VeinCurve& v : out.veins.veins)
        kept.push_back(v.leftBranch);
    for (const VeinCurve& v : withPrior.veins.veins)
        keptWithPrior.push_back(v.leftBranch);
    EXPECT_EQ(keptWithPrior, kept);
}

INSTANTIATE_TEST_SUITE_P(Seeds, OracleHand, testing::Values(1, 2, 3));

TEST(VeinReconstructor, RefusesGraphsOfAnotherImageSize) {
    const geometry::Rig rig = testRig();
    VeinReconstructor recon(rig);
    segmentation::CenterlineGraph l, r;
    l.imageSize = {640, 512};
    r.imageSize = rig.right.size;
    VeinFrame out;
    const Status s = recon.reconstruct({&l, &r}, out);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().kind, ErrorKind::BadInput);
    EXPECT_NE(s.error().message.find("640x512"), std::string::npos) << s.error().message;
    EXPECT_FALSE(recon.reconstruct({&l, nullptr}, out).ok());
    // Empty graphs of the right size: no veins, no error.
    l.imageSize = rig.left.size;
    ASSERT_TRUE(recon.reconstruct({&l, &r}, out).ok());
    EXPECT_TRUE(out.veins.veins.empty());
    // Nothing to track from.
    EXPECT_EQ(recon.plan(1.0), FrameMode::Full);
}

TEST(TransferPrior, PlaneThroughTheConvergencePoint) {
    const geometry::Rig rig = testRig();
    const StereoGeometry g(rig);
    const TransferModel m = planePrior(g, {});
    const cv::Vec3d c = g.convergencePoint();
    cv::Point2d rl, rr;
    ASSERT_TRUE(g.projectRectified(Side::Left, c, rl));
    ASSERT_TRUE(g.projectRectified(Side::Right, c, rr));
    EXPECT_NEAR(m.disparityAt(rl), rl.x - rr.x, 1e-6);
}

} // namespace
} // namespace vl::stereo
