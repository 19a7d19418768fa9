// The stages of the segmentation one by one, on synthetic inputs with known answers: IUWT,
// Hessian features on tubes of known width and direction, thinning, the skeleton graph,
// the spline fit and its widths, the hand mask and the matched filter.
#include <cmath>
#include <numeric>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "pipeline/segmentation/branch_spline.h"
#include "pipeline/segmentation/gaussian_matched_filter.h"
#include "pipeline/segmentation/hand_mask.h"
#include "pipeline/segmentation/hessian_features.h"
#include "pipeline/segmentation/image_kernels.h"
#include "pipeline/segmentation/iuwt.h"
#include "pipeline/segmentation/line_profile.h"
#include "pipeline/segmentation/skeleton_tracer.h"
#include "pipeline/segmentation/thinning.h"
#include "tests/segmentation/segmentation_metrics.h"
#include "tests/segmentation/synthetic_images.h"

namespace vl::segmentation {
namespace {

cv::Mat1f brightVessels(const cv::Mat1b& image) {
    cv::Mat1f f;
    image.convertTo(f, CV_32F, 1.0 / 255);
    return 1.f - f;
}

HessianFeatures makeFeatures(cv::Size s) {
    HessianFeatures f;
    f.rough.create(s);
    f.similarity.create(s);
    f.scale.create(s);
    f.dirX.create(s);
    f.dirY.create(s);
    f.ratio.create(s);
    f.fine.create(s);
    return f;
}

int neighbours(const cv::Mat1b& m, int y, int x) {
    int n = 0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            n += (dx || dy) && m(y + dy, x + dx);
    return n;
}

// ---------------------------------------------------------------- IUWT
TEST(Iuwt, ConstantImageHasNoDetail) {
    cv::Mat1f img(64, 80, 0.5f), out(img.size());
    Iuwt iuwt;
    iuwt.compute(img, {1, 4}, out);
    double lo, hi;
    cv::minMaxLoc(out, &lo, &hi);
    EXPECT_LT(std::max(std::abs(lo), std::abs(hi)), 1e-5);
}

TEST(Iuwt, WaveletPlanesAddUp) {
    cv::Mat1f img(70, 90);
    cv::RNG(7).fill(img, cv::RNG::UNIFORM, 0, 1);
    cv::Mat1f all(img.size()), first(img.size()), rest(img.size());
    Iuwt iuwt;
    iuwt.compute(img, {1, 3}, all);
    iuwt.compute(img, {1, 1}, first);
    iuwt.compute(img, {2, 3}, rest);
    EXPECT_LT(cv::norm(all - (first + rest), cv::NORM_INF), 1e-5);
}

TEST(Iuwt, BrightLinePeaksSymmetricallyOnItsCentre) {
    cv::Mat1f img(96, 101, 0.2f), out(img.size());
    img.colRange(49, 52).setTo(0.8f); // 3 px wide, centred on column 50
    Iuwt iuwt;
    iuwt.compute(img, {2, 3}, out);
    const float* row = out.ptr<float>(48);
    int best = 0;
    for (int x = 0; x < img.cols; ++x)
        if (row[x] > row[best])
            best = x;
    EXPECT_EQ(best, 50);
    EXPECT_GT(row[50], 0.1f);
    for (int k = 1; k < 20; ++k)
        EXPECT_NEAR(row[50 - k], row[50 + k], 1e-5) << k;
}

// ---------------------------------------------------------------- Hessian features
struct TubeCase {
    float angle;
    float width;
};
class HessianTube : public ::testing::TestWithParam<TubeCase> {};

TEST_P(HessianTube, RoughCoversTheTubeAndDirectionFollowsIt) {
    const TubeCase c = GetParam();
    synthetic::Scene s;
    s.size = {200, 200};
    s.noise = 0.005f;
    const auto r =
        synthetic::render(s, {synthetic::straight({100, 100}, c.angle, 400, c.width, 0.3f)});
    const cv::Mat1f img = brightVessels(r.image);
    HessianFeatures f = makeFeatures(img.size());
    HessianParams p;
    p.sigmaMinPx = 1.5;
    p.sigmaMaxPx = 5;
    p.scales = 3;
    const cv::Mat1b mask(img.size(), uint8_t{1});
    HessianAnalyzer().analyze(img, mask, p, 1.0, f);

    const float a = c.angle * static_cast<float>(CV_PI) / 180.f;
    const cv::Point2f d(std::cos(a), std::sin(a));
    cv::Mat1f dist;
    cv::distanceTransform(r.centreline == 0, dist, cv::DIST_L2, 3);
    int onLine = 0, rough = 0, far = 0, farRough = 0;
    double alignment = 0;
    for (int y = 20; y < 180; ++y)
        for (int x = 20; x < 180; ++x) {
            if (r.centreline(y, x)) {
                ++onLine;
                rough += f.rough(y, x);
                alignment += std::abs(f.dirX(y, x) * d.x + f.dirY(y, x) * d.y);
                EXPECT_TRUE(darkerThanBothSides(f, x, y, 2.f)) << x << "," << y;
            } else if (dist(y, x) > 3 * c.width) {
                ++far;
                farRough += f.rough(y, x);
            }
        }
    ASSERT_GT(onLine, 100);
    EXPECT_GT(double(rough) / onLine, 0.97);
    EXPECT_GT(alignment / onLine, 0.98); // |cos| of the angle between v1 and the tube
    EXPECT_LT(double(farRough) / far, 0.01);
}

INSTANTIATE_TEST_SUITE_P(AnglesAndWidths, HessianTube,
                         ::testing::Values(TubeCase{0, 4}, TubeCase{30, 6}, TubeCase{75, 8},
                                           TubeCase{120, 5}, TubeCase{160, 10}));

TEST(HessianFeatures, BestScaleGrowsWithTheTubeWidth) {
    HessianParams p;
    p.sigmaMinPx = 1;
    p.sigmaMaxPx = 8;
    p.scales = 6;
    double meanScale[2] = {};
    const float widths[2] = {3, 14};
    for (int k = 0; k < 2; ++k) {
        synthetic::Scene s;
        s.size = {160, 160};
        s.noise = 0.002f;
        const auto r =
            synthetic::render(s, {synthetic::straight({80, 80}, 20, 400, widths[k], 0.3f)});
        const cv::Mat1f img = brightVessels(r.image);
        HessianFeatures f = makeFeatures(img.size());
        HessianAnalyzer().analyze(img, cv::Mat1b(img.size(), uint8_t{1}), p, 1.0, f);
        int n = 0;
        for (int y = 30; y < 130; ++y)
            for (int x = 30; x < 130; ++x)
                if (r.centreline(y, x)) {
                    meanScale[k] += f.sigma[f.scale(y, x)];
                    ++n;
                }
        meanScale[k] /= n;
    }
    EXPECT_LT(meanScale[0], 2.5);
    EXPECT_GT(meanScale[1], 4.0);
}

TEST(HessianFeatures, OneSidedEdgeFailsTheBothSidesTest) {
    // A dark-to-bright step: the Hessian answers its dark side like a valley, but it is no vein.
    cv::Mat1f img(120, 120, 0.f);
    img.colRange(60, 120).setTo(-0.5f); // bright-vessel convention: the bright side is low
    HessianFeatures f = makeFeatures(img.size());
    HessianParams p;
    p.sigmaMinPx = 2;
    p.sigmaMaxPx = 4;
    HessianAnalyzer().analyze(img, cv::Mat1b(img.size(), uint8_t{1}), p, 1.0, f);
    int tested = 0;
    for (int x = 50; x < 70; ++x)
        if (f.ratio(60, x) > 0) {
            ++tested;
            EXPECT_FALSE(darkerThanBothSides(f, x, 60, 2.f)) << x;
        }
    EXPECT_GT(tested, 0);
}

// ---------------------------------------------------------------- thinning
cv::Mat1b binary(cv::Size s) {
    return cv::Mat1b(s, uint8_t{0});
}

TEST(Thinning, BarBecomesAOnePixelLine) {
    cv::Mat1b img = binary({80, 40});
    img(cv::Rect(15, 15, 45, 9)).setTo(1);
    Thinning().thin(img);
    int pixels = 0;
    for (int y = 1; y < img.rows - 1; ++y)
        for (int x = 1; x < img.cols - 1; ++x)
            if (img(y, x)) {
                ++pixels;
                EXPECT_LE(neighbours(img, y, x), 2) << x << "," << y;
            }
    EXPECT_GE(pixels, 30);
    EXPECT_LE(pixels, 45);
    cv::Mat labels;
    EXPECT_EQ(cv::connectedComponents(img, labels, 8), 2); // background + one line
}

TEST(Thinning, DiagonalLinesHaveNoStaircaseCorners) {
    cv::Mat1b img = binary({100, 100});
    cv::line(img, {10, 12}, {88, 70}, cv::Scalar(1), 7);
    cv::line(img, {10, 85}, {80, 20}, cv::Scalar(1), 5);
    Thinning().thin(img);
    for (int y = 0; y + 1 < img.rows; ++y)
        for (int x = 0; x + 1 < img.cols; ++x)
            EXPECT_FALSE(img(y, x) && img(y, x + 1) && img(y + 1, x) && img(y + 1, x + 1))
                << "2x2 block at " << x << "," << y;
}

TEST(Thinning, PreservesComponentsAndHoles) {
    cv::Mat1b img = binary({160, 120});
    cv::circle(img, {45, 45}, 25, cv::Scalar(1), 8);            // a ring: one hole
    cv::rectangle(img, {90, 20}, {140, 60}, cv::Scalar(1), -1); // a block
    cv::line(img, {20, 100}, {140, 95}, cv::Scalar(1), 6);      // a thick line
    const auto count = [](const cv::Mat1b& m) {
        cv::Mat labels;
        const int fg = cv::connectedComponents(m, labels, 8) - 1;
        const cv::Mat1b inv = m == 0;
        const int bg = cv::connectedComponents(inv, labels, 4) - 1;
        return std::pair{fg, bg};
    };
    const auto before = count(img);
    Thinning().thin(img);
    EXPECT_EQ(count(img), before);
}

// ---------------------------------------------------------------- skeleton graph
TEST(SkeletonTracer, YShapeHasOneJunctionAndThreeEnds) {
    cv::Mat1b img = binary({120, 120});
    cv::line(img, {60, 60}, {60, 110}, cv::Scalar(1), 5);
    cv::line(img, {60, 60}, {20, 15}, cv::Scalar(1), 5);
    cv::line(img, {60, 60}, {105, 20}, cv::Scalar(1), 5);
    Thinning().thin(img);
    SkeletonGraph g;
    cv::Mat1i label(img.size());
    SkeletonTracer tracer;
    tracer.trace(img, g, label);
    int ends = 0, junctions = 0;
    for (const auto& n : g.nodes) {
        if (n.end)
            ++ends;
        else {
            ++junctions;
            EXPECT_EQ(n.degree, 3);
            EXPECT_NEAR(n.position.x, 60, 4);
            EXPECT_NEAR(n.position.y, 60, 4);
        }
    }
    EXPECT_EQ(ends, 3);
    EXPECT_EQ(junctions, 1);
    EXPECT_EQ(g.branches.size(), 3u);
    // Every skeleton pixel is in exactly one branch or node.
    size_t nodePixels = 0;
    for (const auto& n : g.nodes)
        nodePixels += static_cast<size_t>(n.pixels);
    EXPECT_EQ(g.pixels.size() + nodePixels, static_cast<size_t>(cv::countNonZero(img)));
}

TEST(SkeletonTracer, ClosedLoopGetsOneJointNode) {
    cv::Mat1b img = binary({100, 100});
    cv::circle(img, {50, 50}, 30, cv::Scalar(1), 3);
    Thinning().thin(img);
    SkeletonGraph g;
    cv::Mat1i label(img.size());
    SkeletonTracer().trace(img, g, label);
    ASSERT_EQ(g.nodes.size(), 1u);
    ASSERT_EQ(g.branches.size(), 1u);
    EXPECT_EQ(g.branches[0].startNode, g.branches[0].endNode);
    EXPECT_EQ(g.nodes[0].degree, 2);
    EXPECT_GT(g.branches[0].count, 150);
}

TEST(SkeletonTracer, PruneRemovesShortSpursButKeepsTheLine) {
    cv::Mat1b img = binary({140, 60});
    cv::line(img, {10, 30}, {130, 30}, cv::Scalar(1), 1);
    cv::line(img, {70, 30}, {70, 24}, cv::Scalar(1), 1); // a 6-pixel spur
    SkeletonGraph g;
    cv::Mat1i label(img.size());
    SkeletonTracer tracer;
    tracer.trace(img, g, label);
    ASSERT_EQ(g.branches.size(), 3u);
    EXPECT_TRUE(SkeletonTracer::prune(img, g, /*minSpur=*/10, /*minIsolated=*/10));
    Thinning().thin(img);
    tracer.trace(img, g, label);
    ASSERT_EQ(g.branches.size(), 1u);
    EXPECT_GT(g.branches[0].count, 110);
}

// ---------------------------------------------------------------- spline fit and widths
TEST(BranchSpline, NoisyArcBecomesASmoothArcWithTangents) {
    std::vector<cv::Point2f> pts;
    cv::RNG rng(3);
    const cv::Point2f c(100, 100);
    const float radius = 60;
    for (int i = 0; i <= 120; ++i) {
        const float a = static_cast<float>(i) * 0.01f;
        pts.emplace_back(c.x + radius * std::cos(a) + static_cast<float>(rng.uniform(-0.5, 0.5)),
                         c.y + radius * std::sin(a) + static_cast<float>(rng.uniform(-0.5, 0.5)));
    }
    cv::Mat1f iuwt(220, 220, 0.f);
    cv::Mat1b scale(iuwt.size(), uint8_t{0});
    const float scaleWidth[1] = {4.f};
    SplineSettings s;
    s.knotSpacing = 12;
    s.sampleSpacing = 1;
    CenterlineGraph g;
    BranchSpline spline;
    const CenterlineBranch b = spline.fit(pts, false, false, iuwt, scale, scaleWidth, s, g);
    ASSERT_GT(b.pointCount, 60u);
    EXPECT_NEAR(b.length, radius * 1.2f, 1.0f); // the arc's length
    for (const auto& p : g.pointsOf(b)) {
        const cv::Point2f r = p.position - c;
        const float rl = std::hypot(r.x, r.y);
        // Within the +-0.5 px noise of the input (aarch64's fused multiply-adds put one sample
        // 0.41 px off where x86-64 stays under 0.4).
        EXPECT_NEAR(rl, radius, 0.5f);
        EXPECT_NEAR(std::hypot(p.tangent.x, p.tangent.y), 1.f, 1e-4f);
        // The first and last samples depend on the end pieces only, which have less data.
        const long i = &p - g.pointsOf(b).data();
        const bool end = i < 2 || i + 2 >= static_cast<long>(b.pointCount);
        EXPECT_LT(std::abs((r.x * p.tangent.x + r.y * p.tangent.y) / rl), end ? 0.15f : 0.06f) << i;
        EXPECT_NEAR(p.width, 4.f, 1e-3f); // no profile in a flat image: the scale's width
    }
}

class SplineWidth : public ::testing::TestWithParam<float> {};

TEST_P(SplineWidth, MeasuredAcrossTheIuwtProfile) {
    const float w = GetParam();
    synthetic::Scene s;
    s.size = {240, 120};
    s.noise = 0.003f;
    s.blurSigma = 0.7f;
    const auto r = synthetic::render(s, {synthetic::straight({120, 60}, 10, 400, w, 0.3f)});
    const cv::Mat1f img = brightVessels(r.image);
    cv::Mat1f iuwt(img.size());
    Iuwt().compute(img, {1, 4}, iuwt);
    const float a = 10.f * static_cast<float>(CV_PI) / 180.f;
    std::vector<cv::Point2f> pts;
    for (int i = -80; i <= 80; i += 2)
        pts.emplace_back(120.f + static_cast<float>(i) * std::cos(a),
                         60.f + static_cast<float>(i) * std::sin(a));
    const cv::Mat1b scale(img.size(), uint8_t{0});
    const float fallback[1] = {1.f};
    SplineSettings set;
    set.maxWidth = 40;
    CenterlineGraph g;
    const CenterlineBranch b = BranchSpline().fit(pts, false, false, iuwt, scale, fallback, set, g);
    EXPECT_NEAR(b.meanWidth, w, 0.2f * w + 1.f) << "width " << w;
    for (const auto& p : g.pointsOf(b))
        EXPECT_GT(p.contrast, 0.f);
}

INSTANTIATE_TEST_SUITE_P(Widths, SplineWidth, ::testing::Values(4.f, 8.f, 14.f));

TEST(BranchSpline, RidgeRefinementMovesPointsOntoThePeak) {
    cv::Mat1f ridge(60, 60);
    for (int y = 0; y < 60; ++y)
        for (int x = 0; x < 60; ++x)
            ridge(y, x) = std::exp(-0.5f * std::pow((static_cast<float>(y) - 30.4f) / 2.f, 2.f));
    const cv::Mat1f dirX(ridge.size(), 1.f), dirY(ridge.size(), 0.f);
    std::vector<cv::Point2f> pts;
    for (int x = 5; x < 55; ++x)
        pts.emplace_back(static_cast<float>(x), 30.f);
    BranchSpline::refineToRidge(pts, ridge, dirX, dirY);
    for (size_t i = 1; i + 1 < pts.size(); ++i)
        EXPECT_NEAR(pts[i].y, 30.4f, 0.1f);
    EXPECT_FLOAT_EQ(pts.front().y, 30.f); // the nodes stay
}

// ---------------------------------------------------------------- hand mask
TEST(HandMasker, FindsTheLitHandAndNothingInTheDark) {
    synthetic::Scene s;
    s.size = {320, 256};
    s.handCentre = {160, 128};
    s.handAxes = {220, 150};
    const auto r = synthetic::render(s, {});
    cv::Mat1b mask;
    HandMaskParams p;
    p.borderPx = 0;
    HandMasker hand;
    const double share = hand.compute(r.image, 1, p, mask);
    const auto sc = metrics::compare(mask, r.hand, cv::Mat());
    EXPECT_GT(sc.dice, 0.97);
    EXPECT_NEAR(share, cv::countNonZero(r.hand) / double(r.hand.total()), 0.03);
    const cv::Mat1b dark(s.size, uint8_t{8});
    EXPECT_EQ(hand.compute(dark, 1, p, mask), 0.0);
    EXPECT_EQ(cv::countNonZero(mask), 0);
}

TEST(HandMasker, FingerRootMarginKeepsTheSearchAwayFromTheFingers) {
    // A palm with three fingers 12 px wide to its right.
    cv::Mat1f img(256, 320, 0.05f);
    cv::rectangle(img, cv::Rect(60, 60, 200, 140), 0.8f, cv::FILLED);
    for (int y : {80, 124, 168})
        cv::rectangle(img, cv::Rect(260, y, 50, 12), 0.8f, cv::FILLED);
    HandMaskParams p;
    p.borderPx = 0;
    p.smoothPx = 0;
    p.fingerWidthPx = 40;
    HandMasker hand;
    cv::Mat1b mask(img.size()), core(img.size());
    p.fingerRootMarginPx = 0;
    ASSERT_GT(hand.compute(img, false, p, 1.0, mask, &core), 0.2);
    EXPECT_TRUE(mask(130, 290));  // a finger is hand...
    EXPECT_FALSE(core(130, 290)); // ... but not searched
    EXPECT_TRUE(core(130, 250));  // the root of the finger is
    p.fingerRootMarginPx = 30;
    ASSERT_GT(hand.compute(img, false, p, 1.0, mask, &core), 0.2);
    EXPECT_FALSE(core(130, 250)); // now it is not
    EXPECT_TRUE(core(130, 150));  // the middle of the palm still is
    EXPECT_TRUE(core(130, 70));   // and so is its far side
}

TEST(Kernels, SquareMorphologyMatchesOpenCv) {
    cv::RNG rng(7);
    for (const int r : {1, 3, 14, 60}) { // 60: a window wider than the rows
        cv::Mat1b src(61, 97);
        rng.fill(src, cv::RNG::UNIFORM, 0, 100);
        src = (src > 80) / 255 * 255; // sparse 0/255 specks
        if (r >= 14)
            src = 255 - src; // dense: erosion has something to do
        const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {2 * r + 1, 2 * r + 1});
        cv::Mat1b want, got, tmp;
        cv::dilate(src, want, k, {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
        kernels::dilateSquare(src, r, tmp, got);
        EXPECT_EQ(cv::norm(want, got, cv::NORM_INF), 0) << "dilate r " << r;
        cv::erode(src, want, k, {-1, -1}, 1, cv::BORDER_CONSTANT, 255);
        kernels::erodeSquare(src, r, tmp, got);
        EXPECT_EQ(cv::norm(want, got, cv::NORM_INF), 0) << "erode r " << r;
        got = src.clone(); // in place
        kernels::erodeSquare(got, r, tmp, got);
        EXPECT_EQ(cv::norm(want, got, cv::NORM_INF), 0) << "erode in place r " << r;
    }
}

namespace {
// Random blobs, 0/1, inside a bigger buffer: the kernels get the non-continuous views the
// segmenter hands them (work areas are ROIs of frame-sized buffers).
cv::Mat1b blobView(cv::Mat1b& buffer, int seed, int threshold) {
    cv::RNG rng(static_cast<uint64_t>(seed));
    buffer.create(90, 140);
    cv::Mat1f noise(buffer.size());
    rng.fill(noise, cv::RNG::UNIFORM, 0.f, 1.f);
    cv::GaussianBlur(noise, noise, {0, 0}, 1.5);
    cv::normalize(noise, noise, 0, 100, cv::NORM_MINMAX);
    for (int y = 0; y < buffer.rows; ++y)
        for (int x = 0; x < buffer.cols; ++x)
            buffer(y, x) = noise(y, x) > static_cast<float>(threshold) ? 1 : 0;
    return buffer(cv::Rect(7, 5, 121, 77));
}
} // namespace

TEST(Kernels, ComponentsAndHolesMatchOpenCv) {
    std::vector<int> stack, members;
    cv::Mat1b visited;
    int totalHoles = 0;
    for (int seed = 1; seed <= 6; ++seed) {
        cv::Mat1b buffer;
        const cv::Mat1b view = blobView(buffer, seed, 45 + 4 * seed);
        const cv::Mat1b src = view.clone();
        cv::Mat1i label;
        cv::Mat stats, centroids;
        // removeSmallComponents: 8-connected components under 12 pixels go.
        const int n = cv::connectedComponentsWithStats(src, label, stats, centroids, 8);
        cv::Mat1b want(src.size(), uint8_t{0});
        for (int y = 0; y < src.rows; ++y)
            for (int x = 0; x < src.cols; ++x)
                want(y, x) = label(y, x) > 0 && stats.at<int>(label(y, x), cv::CC_STAT_AREA) >= 12;
        cv::Mat1b got = view;
        kernels::removeSmallComponents(got, 12, visited, stack, members);
        EXPECT_EQ(cv::norm(want, got, cv::NORM_INF), 0) << "removeSmallComponents, seed " << seed;
        // keepLargestComponent.
        kernels::copy(src, view);
        int largest = 0;
        for (int k = 1; k < n; ++k)
            largest = std::max(largest, stats.at<int>(k, cv::CC_STAT_AREA));
        EXPECT_EQ(kernels::keepLargestComponent(got, visited, stack, members), largest);
        EXPECT_EQ(cv::countNonZero(got), largest);
        // fillHoles: 4-connected zero regions off the border, of at most 20 pixels.
        kernels::copy(src, view);
        const cv::Mat1b zeros = src == 0;
        const int nz = cv::connectedComponentsWithStats(zeros, label, stats, centroids, 4);
        std::vector<bool> border(static_cast<size_t>(nz), false);
        for (int y = 0; y < src.rows; ++y)
            for (int x = 0; x < src.cols; ++x)
                if (y == 0 || x == 0 || y == src.rows - 1 || x == src.cols - 1)
                    border[static_cast<size_t>(label(y, x))] = true;
        int holes = 0;
        for (int y = 0; y < src.rows; ++y)
            for (int x = 0; x < src.cols; ++x) {
                const int l = label(y, x);
                const bool hole = l > 0 && !border[static_cast<size_t>(l)] &&
                                  stats.at<int>(l, cv::CC_STAT_AREA) <= 20;
                want(y, x) = src(y, x) || hole ? 1 : 0;
                holes += hole;
            }
        kernels::fillHoles(got, 20, visited, stack, members);
        EXPECT_EQ(cv::norm(want, got, cv::NORM_INF), 0) << "fillHoles, seed " << seed;
        totalHoles += holes;
    }
    EXPECT_GT(totalHoles, 0) << "the blobs should have made some holes to fill";
}

TEST(Kernels, NearestSeedIsTheChamferNearest) {
    cv::Mat1i seedBuffer(70, 90, -1);
    cv::Mat1i seeds = seedBuffer(cv::Rect(3, 4, 80, 60));
    const std::vector<cv::Point> at = {{5, 7}, {60, 12}, {33, 50}, {70, 55}, {40, 30}};
    for (size_t i = 0; i < at.size(); ++i)
        seeds(at[i]) = static_cast<int>(i);
    cv::Mat1f dist;
    kernels::nearestSeed(seeds, dist);
    // The 3-4 chamfer distance in pixels: 4/3 per diagonal step, 1 per straight one.
    const auto chamfer = [](cv::Point a, cv::Point b) {
        const int dx = std::abs(a.x - b.x), dy = std::abs(a.y - b.y);
        return (4.f * static_cast<float>(std::min(dx, dy)) +
                3.f * static_cast<float>(std::abs(dx - dy))) /
               3.f;
    };
    for (int y = 0; y < seeds.rows; ++y)
        for (int x = 0; x < seeds.cols; ++x) {
            float best = 1e9f;
            for (const cv::Point& q : at)
                best = std::min(best, chamfer({x, y}, q));
            ASSERT_NEAR(dist(y, x), best, 1e-4) << x << "," << y;
            const int id = seeds(y, x);
            ASSERT_TRUE(id >= 0 && id < static_cast<int>(at.size()));
            ASSERT_NEAR(chamfer({x, y}, at[static_cast<size_t>(id)]), best, 1e-4) << x << "," << y;
        }
}

TEST(Kernels, FillOutsideMaskContinuesTheInsideOutwards) {
    cv::Mat1f buffer(60, 80, 5.f);
    cv::Mat1f image = buffer(cv::Rect(4, 3, 70, 50));
    cv::Mat1b mask(image.size(), uint8_t{0});
    cv::circle(mask, {35, 25}, 12, 1, cv::FILLED);
    for (int y = 0; y < image.rows; ++y)
        for (int x = 0; x < image.cols; ++x)
            image(y, x) = mask(y, x) ? 1.f + 0.01f * static_cast<float>(x) : -100.f;
    const cv::Mat1f before = image.clone();
    cv::Mat_<uint16_t> distance;
    std::vector<int> order;
    kernels::fillOutsideMask(image, mask, 4, distance, order);
    float insideMean = 0;
    int count = 0;
    for (int y = 0; y < image.rows; ++y)
        for (int x = 0; x < image.cols; ++x) {
            if (mask(y, x)) {
                ASSERT_EQ(image(y, x), before(y, x)); // the inside is not touched
                insideMean += before(y, x);
                ++count;
            }
        }
    insideMean /= static_cast<float>(count);
    // Within the margin: values of the nearby inside (1.13-1.47 across the disc), not -100;
    // beyond it: the inside mean.
    EXPECT_NEAR(image(25, 35 + 14), 1.47f, 0.03f);
    EXPECT_NEAR(image(25, 35 - 14), 1.23f, 0.03f);
    EXPECT_NEAR(image(2, 2), insideMean, 1e-4f);
    EXPECT_EQ(buffer(0, 0), 5.f); // outside the view: untouched
}

namespace {
// The outside fill as its contract reads: an onion peeling, ring after ring, each new pixel the
// mean of its 8-neighbours that have a value (summed in raster order), then the inside mean.
void peelOutside(cv::Mat1f& image, const cv::Mat1b& mask, int margin) {
    cv::Mat1b has = mask.clone();
    double sum = 0;
    int count = 0;
    for (int y = 0; y < image.rows; ++y)
        for (int x = 0; x < image.cols; ++x)
            if (mask(y, x)) {
                sum += image(y, x);
                ++count;
            }
    for (int ring = 0; ring < margin; ++ring) {
        cv::Mat1f next = image.clone();
        cv::Mat1b grown = has.clone();
        for (int y = 0; y < image.rows; ++y)
            for (int x = 0; x < image.cols; ++x) {
                if (has(y, x))
                    continue;
                float s = 0.f;
                int n = 0;
                for (int yy = std::max(0, y - 1); yy <= std::min(image.rows - 1, y + 1); ++yy)
                    for (int xx = std::max(0, x - 1); xx <= std::min(image.cols - 1, x + 1); ++xx)
                        if (has(yy, xx)) {
                            s += image(yy, xx);
                            ++n;
                        }
                if (n > 0) {
                    next(y, x) = s / static_cast<float>(n);
                    grown(y, x) = 1;
                }
            }
        image = next;
        has = grown;
    }
    for (int y = 0; y < image.rows; ++y)
        for (int x = 0; x < image.cols; ++x)
            if (!has(y, x))
                image(y, x) = static_cast<float>(sum / count);
}
} // namespace

TEST(Kernels, FillOutsideMaskIsTheRingByRingPeeling) {
    cv::RNG rng(7);
    for (int trial = 0; trial < 12; ++trial) {
        const cv::Size size(23 + rng.uniform(0, 60), 17 + rng.uniform(0, 50));
        cv::Mat1b mask(size, uint8_t{0});
        for (int k = rng.uniform(1, 5); k > 0; --k) // blobs, some touching the edges
            cv::ellipse(mask, {rng.uniform(0, size.width), rng.uniform(0, size.height)},
                        {rng.uniform(1, 12), rng.uniform(1, 9)}, rng.uniform(0., 180.), 0, 360, 1,
                        cv::FILLED);
        cv::Mat1f image(size);
        rng.fill(image, cv::RNG::UNIFORM, -3.f, 3.f);
        cv::Mat1f expected = image.clone();
        const int margin = rng.uniform(0, 30);
        peelOutside(expected, mask, margin);
        cv::Mat_<uint16_t> distance;
        std::vector<int> order;
        kernels::fillOutsideMask(image, mask, margin, distance, order);
        for (int y = 0; y < size.height; ++y)
            for (int x = 0; x < size.width; ++x)
                ASSERT_EQ(image(y, x), expected(y, x))
                    << "trial " << trial << " margin " << margin << " at " << x << "," << y;
    }
}

// ---------------------------------------------------------------- line sharpness
namespace {
// A horizontal dark line through y = 40.3 on a 200-level background: a box of `width`
// blurred by a Gaussian of `sigma` (erf difference), `depth` levels deep at its centre.
cv::Mat1b darkLine(float width, float sigma, float depth) {
    cv::Mat1b img(80, 80);
    const auto profile = [&](float d) {
        const float s = std::sqrt(2.f) * sigma;
        return 0.5f * (std::erf((d + 0.5f * width) / s) - std::erf((d - 0.5f * width) / s));
    };
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x)
            img(y, x) = cv::saturate_cast<uint8_t>(
                200.f - depth * profile(static_cast<float>(y) - 40.3f) / profile(0.f));
    return img;
}
} // namespace

TEST(LineSharpness, SkinMarksAreSharpVeinsAreNot) {
    LineProfileSettings s;
    const cv::Point2f c(40.f, 41.f), n(0.f, 1.f); // a skeleton pixel near the line
    const float crease = lineHalfWidth(darkLine(1.5f, 0.7f, 60.f), c, n, s);
    const float vein = lineHalfWidth(darkLine(10.f, 5.f, 30.f), c, n, s);
    EXPECT_GT(crease, 0.f);
    EXPECT_LT(crease, 2.f);
    EXPECT_GT(vein, 6.f);
    // The sign of the normal does not matter.
    EXPECT_NEAR(lineHalfWidth(darkLine(10.f, 5.f, 30.f), c, -n, s), vein, 1e-4f);
}

TEST(LineCentre, FittedWithItsSlopingBackgroundTheCentreIsNotBiased) {
    // A blurred vein centred at y = 40.3 on a background that brightens by 1.5 levels per px
    // across it (the LED falloff): its darkest pixel is pulled towards the darker side.
    cv::Mat1f img(80, 80);
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) {
            const float d = static_cast<float>(y) - 40.3f;
            img(y, x) = 120.f + 1.5f * d - 25.f * std::exp(-0.5f * d * d / 36.f);
        }
    int darkest = 0;
    for (int y = 30; y <= 50; ++y)
        darkest = img(y, 40) < img(darkest, 40) ? y : darkest;
    EXPECT_GT(std::abs(static_cast<float>(darkest) - 40.3f), 1.5f) << "the test needs a bias";
    LineCentreSettings s;
    s.reach = 16;
    float shift = 0;
    const cv::Point2f start(40.f, 43.f), n(0.f, 1.f);
    ASSERT_TRUE(fitLineCentre(img, start, n, 6.f, s, shift));
    EXPECT_NEAR(start.y + shift, 40.3f, 0.3f);
    // No dip: no centre.
    const cv::Mat1f ramp = img - img + 100.f;
    EXPECT_FALSE(fitLineCentre(ramp, start, n, 6.f, s, shift));
}

TEST(LineCentre, ALongerAverageAlongTheLineHoldsTheCentreInTheNoise) {
    // A faint blurred vein at y = 60.4 under noise of about its own depth (the skin's texture
    // and the sensor at a vein's 5 % contrast): fitted at points along it, the centre strays
    // less when the profile is averaged over +-5 px along the line (the segmenter's
    // profile_fit_along_px) than over +-2.
    cv::Mat1f img(120, 400);
    cv::RNG rng(7);
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) {
            const float d = static_cast<float>(y) - 60.4f;
            img(y, x) = 100.f - 5.f * std::exp(-0.5f * d * d / 36.f) +
                        static_cast<float>(rng.gaussian(5.0));
        }
    const auto meanError = [&](int alongHalf) {
        LineCentreSettings s;
        s.reach = 16;
        s.alongHalf = alongHalf;
        double sum = 0;
        int n = 0;
        for (int x = 20; x < img.cols - 20; x += 4) {
            const cv::Point2f start(static_cast<float>(x), 61.f);
            float shift = 0;
            // A failed fit counts as the largest error the search allows.
            sum += fitLineCentre(img, start, {0.f, 1.f}, 6.f, s, shift)
                       ? std::abs(start.y + shift - 60.4f)
                       : s.maxShift;
            ++n;
        }
        return sum / n;
    };
    const double shortAverage = meanError(2), longAverage = meanError(5);
    EXPECT_LT(longAverage, 0.8 * shortAverage) << shortAverage << " px -> " << longAverage;
    EXPECT_LT(longAverage, 1.5);
}

TEST(LineSharpness, NoLineOrNoRoomGivesNoAnswer) {
    LineProfileSettings s;
    EXPECT_LT(lineHalfWidth(cv::Mat1b(80, 80, uint8_t{200}), {40.f, 40.f}, {0.f, 1.f}, s), 0.f);
    // A bright line is no dark line, unless asked for.
    cv::Mat1b bright = 255 - darkLine(1.5f, 0.7f, 60.f);
    EXPECT_LT(lineHalfWidth(bright, {40.f, 41.f}, {0.f, 1.f}, s), 0.f);
    s.dark = false;
    EXPECT_GT(lineHalfWidth(bright, {40.f, 41.f}, {0.f, 1.f}, s), 0.f);
    // The profile would leave the image.
    EXPECT_LT(lineHalfWidth(darkLine(1.5f, 0.7f, 60.f), {40.f, 5.f}, {0.f, 1.f}, s), 0.f);
}

// ---------------------------------------------------------------- matched filter
TEST(GaussianMatchedFilter, KernelsHaveZeroMeanAndFindAVessel) {
    std::vector<cv::Mat1f> bank;
    GaussianMatchedFilter::makeKernels(2.0, 9.0, 12, bank);
    ASSERT_EQ(bank.size(), 12u);
    for (const auto& k : bank)
        EXPECT_NEAR(cv::sum(k)[0], 0.0, 1e-4);

    synthetic::Scene s;
    s.size = {200, 160};
    s.noise = 0.01f;
    const auto r = synthetic::render(s, {synthetic::straight({100, 80}, 35, 400, 6, 0.3f)});
    SegmentationParams p;
    p.downsample = 1;
    p.hand.enabled = false;
    p.gmf.sigmaPx = 2;
    p.gmf.lengthPx = 9;
    p.gmf.minComponentAreaPx2 = 20;
    GmfResult out;
    ASSERT_TRUE(GaussianMatchedFilter().run(r.image, cv::Mat(), p, out).ok());
    EXPECT_GT(metrics::compare(out.mask, r.truth, cv::Mat()).dice, 0.6);
}

TEST(GaussianMatchedFilter, RefusesImagesTooSmallOrTooLargeNamingTheirSize) {
    SegmentationParams p;
    p.downsample = 4;
    GmfResult out;
    const Status small = GaussianMatchedFilter().run(cv::Mat1b(20, 31, uint8_t{100}), {}, p, out);
    ASSERT_FALSE(small.ok());
    EXPECT_EQ(small.error().kind, ErrorKind::BadInput);
    EXPECT_NE(small.error().message.find("31x20, too small for downsample 4"), std::string::npos)
        << small.error().message;
    const Status tall = GaussianMatchedFilter().run(cv::Mat1b(40000, 64, uint8_t{100}), {}, p, out);
    ASSERT_FALSE(tall.ok());
    EXPECT_NE(tall.error().message.find("64x40000, larger than 32767 px"), std::string::npos)
        << tall.error().message;
}

} // namespace
} // namespace vl::segmentation
