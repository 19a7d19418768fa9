// The whole segmenter on synthetic vein images with known truth: topology of the centreline
// graph (a Y gives one junction and three ends), sub-pixel centrelines, widths, the mask,
// bad input, no hand.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "pipeline/segmentation/segmenter.h"
#include "tests/segmentation/segmentation_metrics.h"
#include "tests/segmentation/synthetic_images.h"

namespace vl::segmentation {
namespace {

// Parameters for the synthetic scenes below (vessels 8-12 px wide), independent of the
// device defaults so that tuning those does not move these tests.
SegmentationParams syntheticParams() {
    SegmentationParams p;
    p.downsample = 2;
    p.hand.enabled = false;
    p.hessian.sigmaMinPx = 3;
    p.hessian.sigmaMaxPx = 6;
    p.hessian.scales = 3;
    p.centerline.minSpurPx = 12;
    p.centerline.minBranchPx = 20;
    p.centerline.knotSpacingPx = 24;
    p.centerline.sampleSpacingPx = 2;
    p.refine.closingRadiusPx = 2;
    p.refine.minComponentAreaPx2 = 100;
    p.centerline.minBranchContrast = 0.0;
    p.centerline.minBranchContrastShaded = 0.0;
    return p;
}

float distanceToSegment(cv::Point2f p, cv::Point2f a, cv::Point2f b) {
    const cv::Point2f ab = b - a;
    const float t = std::clamp((p - a).dot(ab) / ab.dot(ab), 0.f, 1.f);
    const cv::Point2f q = a + t * ab - p;
    return std::hypot(q.x, q.y);
}

TEST(Segmenter, YShapedVeinsGiveOneJunctionThreeEndsAndTheirWidths) {
    synthetic::Scene s;
    s.size = {400, 320};
    s.noise = 0.01f;
    s.blurSigma = 1.5f;
    const cv::Point2f fork(200, 170), a(200, 305), b(60, 30), c(345, 40);
    std::vector<synthetic::Vessel> v(3);
    v[0].polyline = {a, fork};
    v[0].width = 12;
    v[1].polyline = {fork, b};
    v[1].width = 9;
    v[2].polyline = {fork, c};
    v[2].width = 9;
    for (auto& x : v)
        x.contrast = 0.25f;
    const auto r = synthetic::render(s, v);
    Segmenter seg(syntheticParams());
    SegmentationResult out;
    ASSERT_TRUE(seg.run(r.image, cv::Mat(), out).ok());

    const CenterlineGraph& g = out.graph;
    int ends = 0, junctions = 0;
    for (const auto& n : g.nodes) {
        if (n.kind == NodeKind::End)
            ++ends;
        if (n.kind == NodeKind::Junction) {
            ++junctions;
            EXPECT_EQ(n.degree, 3);
            EXPECT_LT(cv::norm(n.position - fork), 8.0) << n.position;
        }
    }
    EXPECT_EQ(junctions, 1);
    EXPECT_EQ(ends, 3);
    EXPECT_EQ(g.branches.size(), 3u);
    for (const auto& br : g.branches) {
        ASSERT_GE(br.pointCount, 2u);
        const auto pts = g.pointsOf(br);
        // Ends of a branch sit on its nodes.
        EXPECT_EQ(pts.front().position, g.nodes[static_cast<size_t>(br.startNode)].position);
        EXPECT_EQ(pts.back().position, g.nodes[static_cast<size_t>(br.endNode)].position);
        // Its points follow one of the true vessels, and its width is that vessel's.
        int best = 0;
        double bestDist = 1e9;
        for (int k = 0; k < 3; ++k) {
            double d = 0;
            for (const auto& p : pts)
                d += distanceToSegment(p.position, v[static_cast<size_t>(k)].polyline[0],
                                       v[static_cast<size_t>(k)].polyline[1]);
            if (d < bestDist) {
                bestDist = d;
                best = k;
            }
        }
        EXPECT_LT(bestDist / static_cast<double>(pts.size()), 1.5) << "branch off its vessel";
        EXPECT_NEAR(br.meanWidth, v[static_cast<size_t>(best)].width,
                    0.3 * v[static_cast<size_t>(best)].width);
        for (size_t i = 1; i < pts.size(); ++i) { // tangents point along the branch
            const cv::Point2f step = pts[i].position - pts[i - 1].position;
            EXPECT_GT(step.dot(pts[i].tangent), 0.f);
        }
    }
    ASSERT_EQ(out.mask.size(), r.image.size());
    EXPECT_GT(metrics::compare(out.mask, r.truth, cv::Mat()).dice, 0.8);
}

TEST(Segmenter, CentrelineIsSubPixelAccurate) {
    synthetic::Scene s;
    s.size = {360, 280};
    s.noise = 0.01f;
    s.blurSigma = 1.5f;
    const auto vessel = synthetic::straight({180, 140}, 17, 600, 10, 0.25f);
    const auto r = synthetic::render(s, {vessel});
    Segmenter seg(syntheticParams());
    SegmentationResult out;
    ASSERT_TRUE(seg.run(r.image, cv::Mat(), out, {false, false}).ok());
    ASSERT_FALSE(out.graph.points.empty());
    double sum = 0;
    int n = 0;
    for (const auto& p : out.graph.points) {
        if (p.position.x < 30 || p.position.x > 330) // away from the image border
            continue;
        sum += distanceToSegment(p.position, vessel.polyline[0], vessel.polyline[1]);
        ++n;
    }
    ASSERT_GT(n, 100);
    EXPECT_LT(sum / n, 0.6); // pixels at working resolution are 2 px here
}

TEST(Segmenter, SoftMapRanksVesselsAboveBackground) {
    synthetic::Scene s;
    s.size = {320, 240};
    s.noise = 0.015f;
    const auto r = synthetic::render(s, {synthetic::straight({160, 120}, 60, 500, 8, 0.2f),
                                         synthetic::straight({160, 120}, 150, 500, 6, 0.15f)});
    Segmenter seg(syntheticParams());
    SegmentationResult out;
    ASSERT_TRUE(seg.run(r.image, cv::Mat(), out, {true, true}).ok());
    EXPECT_GT(metrics::auc(out.vesselness, r.truth, cv::Mat()), 0.95);
    for (const auto& p : out.graph.points) {
        EXPECT_GE(p.strength, 0.f);
        EXPECT_LE(p.strength, 1.f);
    }
}

TEST(Segmenter, FovLimitsTheWorkAndTheOutput) {
    synthetic::Scene s;
    s.size = {320, 240};
    const auto r = synthetic::render(s, {synthetic::straight({160, 120}, 0, 500, 8, 0.25f)});
    cv::Mat1b fov(s.size, uint8_t{0});
    fov.colRange(0, 160).setTo(255);
    Segmenter seg(syntheticParams());
    SegmentationResult out;
    ASSERT_TRUE(seg.run(r.image, fov, out, {true, true}).ok());
    EXPECT_GT(cv::countNonZero(out.mask.colRange(0, 150)), 500);
    EXPECT_EQ(cv::countNonZero(out.mask.colRange(160, 320)), 0);
    for (const auto& p : out.graph.points)
        EXPECT_LT(p.position.x, 162.f);
}

// Two parallel veins, a dark and a faint one; the gate set between their measured contrasts
// marks the faint one: still in the graph (stereo may confirm it), not in the mask.
TEST(Segmenter, AFaintBranchStaysInTheGraphButNotInTheMask) {
    synthetic::Scene s;
    s.size = {320, 240};
    s.noise = 0.005f;
    const auto dark = synthetic::straight({160, 80}, 0, 500, 10, 0.3f);
    const auto faint = synthetic::straight({160, 160}, 0, 500, 10, 0.08f);
    const auto r = synthetic::render(s, {dark, faint});
    const auto rowOf = [](const CenterlineGraph& g, const CenterlineBranch& b) {
        return g.pointsOf(b)[b.pointCount / 2].position.y;
    };

    SegmentationParams p = syntheticParams();
    SegmentationResult all;
    {
        Segmenter seg(p);
        ASSERT_TRUE(seg.run(r.image, cv::Mat(), all, {true, false}).ok());
    }
    ASSERT_EQ(all.graph.branches.size(), 2u);
    float darkContrast = 0, faintContrast = 0;
    for (const auto& b : all.graph.branches) {
        EXPECT_FALSE(b.faint);
        (rowOf(all.graph, b) < 120 ? darkContrast : faintContrast) = all.graph.meanContrast(b);
    }
    ASSERT_GT(darkContrast, 1.5f * faintContrast);
    ASSERT_GT(faintContrast, 0.f);
    EXPECT_GT(cv::countNonZero(all.mask.rowRange(150, 170)), 1000);

    p.centerline.minBranchContrast = 0.5 * (darkContrast + faintContrast);
    Segmenter seg(p);
    SegmentationResult gated;
    ASSERT_TRUE(seg.run(r.image, cv::Mat(), gated, {true, false}).ok());
    ASSERT_EQ(gated.graph.branches.size(), 2u);
    for (const auto& b : gated.graph.branches)
        EXPECT_EQ(b.faint, rowOf(gated.graph, b) > 120);
    EXPECT_EQ(cv::countNonZero(gated.mask.rowRange(130, 200)), 0);
    EXPECT_EQ(cv::countNonZero(gated.mask.rowRange(60, 100)),
              cv::countNonZero(all.mask.rowRange(60, 100)));

    // With a shading map (here flat, so the image is unchanged) the shaded gate applies
    // instead: 0 keeps both veins, the same gate marks the faint one again.
    seg.setShading(cv::Mat1f(s.size, 1.f));
    SegmentationResult shaded;
    ASSERT_TRUE(seg.run(r.image, cv::Mat(), shaded, {true, false}).ok());
    ASSERT_EQ(shaded.graph.branches.size(), 2u);
    for (const auto& b : shaded.graph.branches)
        EXPECT_FALSE(b.faint) << "min_branch_contrast_shaded is 0";
    p.centerline.minBranchContrastShaded = p.centerline.minBranchContrast;
    p.centerline.minBranchContrast = 0.0;
    Segmenter shadedGate(p);
    shadedGate.setShading(cv::Mat1f(s.size, 1.f));
    ASSERT_TRUE(shadedGate.run(r.image, cv::Mat(), shaded, {true, false}).ok());
    ASSERT_EQ(shaded.graph.branches.size(), 2u);
    for (const auto& b : shaded.graph.branches)
        EXPECT_EQ(b.faint, rowOf(shaded.graph, b) > 120);
}

TEST(Segmenter, MapsRenderedAfterAGraphOnlyRunEqualTheFullRunsMaps) {
    synthetic::Scene s;
    s.size = {320, 240};
    const auto r = synthetic::render(s, {synthetic::straight({160, 120}, 20, 500, 8, 0.25f)});
    cv::Mat1b fov(s.size, uint8_t{0});
    fov.colRange(0, 200).setTo(255);
    Segmenter full(syntheticParams()), lazy(syntheticParams());
    SegmentationResult want, got;
    EXPECT_FALSE(lazy.renderMaps(cv::Mat(), {true, true}, got).ok()) << "no run yet";
    ASSERT_TRUE(full.run(r.image, fov, want, {true, true}).ok());
    ASSERT_TRUE(lazy.run(r.image, fov, got, {false, false}).ok());
    EXPECT_TRUE(got.mask.empty());
    ASSERT_EQ(got.graph.points.size(), want.graph.points.size());
    ASSERT_FALSE(got.graph.points.empty());
    for (size_t i = 0; i < got.graph.points.size(); ++i) {
        EXPECT_EQ(got.graph.points[i].position, want.graph.points[i].position);
        EXPECT_EQ(got.graph.points[i].strength, 0.f) << "refined later, on demand";
    }
    ASSERT_TRUE(lazy.renderMaps(fov, {true, true}, got).ok());
    EXPECT_GT(cv::countNonZero(want.mask), 500);
    EXPECT_EQ(cv::norm(want.mask, got.mask, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(want.vesselness, got.vesselness, cv::NORM_INF), 0);
    for (size_t i = 0; i < got.graph.points.size(); ++i)
        EXPECT_EQ(got.graph.points[i].strength, want.graph.points[i].strength) << i;
    EXPECT_GT(want.graph.points.front().strength, 0.f);
    EXPECT_FALSE(lazy.renderMaps(cv::Mat1b(10, 10, uint8_t{1}), {true, false}, got).ok())
        << "a FOV of another size";
}

// One segmenter, frames of several sizes: each frame's maps are those of a fresh segmenter
// (the buffers kept between frames must not carry a bigger frame's pixels into a smaller one).
TEST(Segmenter, AFrameOfAnotherSizeGetsTheMapsOfAFreshSegmenter) {
    synthetic::Scene big, small;
    big.size = {400, 300};
    small.size = {320, 240};
    const auto a = synthetic::render(big, {synthetic::straight({200, 150}, 30, 600, 8, 0.25f)});
    const auto b = synthetic::render(small, {synthetic::straight({300, 120}, 80, 400, 8, 0.25f)});
    Segmenter reused(syntheticParams()), fresh(syntheticParams());
    SegmentationResult first, got, want;
    ASSERT_TRUE(reused.run(a.image, cv::Mat(), first, {true, true}).ok());
    ASSERT_TRUE(reused.run(b.image, cv::Mat(), got, {false, false}).ok());
    ASSERT_TRUE(reused.renderMaps(cv::Mat(), {true, true}, got).ok());
    ASSERT_TRUE(fresh.run(b.image, cv::Mat(), want, {true, true}).ok());
    EXPECT_GT(cv::countNonZero(want.mask), 500);
    EXPECT_EQ(cv::norm(want.mask, got.mask, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(want.vesselness, got.vesselness, cv::NORM_INF), 0);
    EXPECT_EQ(reused.workMask().size(), fresh.workMask().size());
}

TEST(Segmenter, NoHandMeansNoVeins) {
    const cv::Mat1b dark(1024, 1280, uint8_t{6});
    Segmenter seg; // device defaults: the hand mask is on
    SegmentationResult out;
    ASSERT_TRUE(seg.run(dark, cv::Mat(), out).ok());
    EXPECT_TRUE(out.graph.branches.empty());
    EXPECT_TRUE(out.analysedBox.empty());
    EXPECT_EQ(out.mask.size(), dark.size());
    EXPECT_EQ(cv::countNonZero(out.mask), 0);
}

TEST(Segmenter, RejectsBadInputAsBadInput) {
    Segmenter seg;
    SegmentationResult out;
    const auto bad = [&](const cv::Mat& img, const cv::Mat& fov) {
        const Status s = seg.run(img, fov, out);
        return !s.ok() && s.error().kind == ErrorKind::BadInput && !s.error().message.empty();
    };
    EXPECT_TRUE(bad(cv::Mat(), cv::Mat()));
    EXPECT_TRUE(bad(cv::Mat(200, 200, CV_8UC3, cv::Scalar::all(100)), cv::Mat()));
    EXPECT_TRUE(bad(cv::Mat(200, 200, CV_64FC1, cv::Scalar(0.5)), cv::Mat()));
    EXPECT_TRUE(bad(cv::Mat1b(200, 200, uint8_t{100}), cv::Mat1b(100, 200, uint8_t{255})));
    EXPECT_TRUE(bad(cv::Mat1b(200, 200, uint8_t{100}), cv::Mat1f(200, 200, 1.f)));
    EXPECT_TRUE(bad(cv::Mat1b(20, 20, uint8_t{100}), cv::Mat())); // too small for downsample 4
    // Too tall for the kernels' packed pixel positions.
    const cv::Mat1b strip(40000, 64, uint8_t{100});
    EXPECT_TRUE(bad(strip, cv::Mat()));
}

// A shading map (skin_shading.h) is divided out of the input before anything else: a vein
// under shading bands as wide as itself is found where it is, as in the unshaded image, while
// without the map the bands' dark stripes become lines of their own.
TEST(Segmenter, DividesTheShadingItIsGivenOutOfItsInput) {
    synthetic::Scene s;
    s.size = {320, 240};
    s.noise = 0.005f;
    const auto r = synthetic::render(s, {synthetic::straight({160, 120}, 10, 500, 10, 0.25f)});
    cv::Mat1f shading(s.size), plain, shaded;
    for (int y = 0; y < s.size.height; ++y)
        for (int x = 0; x < s.size.width; ++x) // bands 10 px wide across the vein, 40 % deep
            shading(y, x) = 0.8f + 0.2f * std::cos(static_cast<float>(x) * 0.2f);
    r.image.convertTo(plain, CV_32F, 1.0 / 255.0);
    shaded = plain.mul(shading);
    Segmenter seg(syntheticParams());
    SegmentationResult ofPlain, unshadedOut, withMap;
    ASSERT_TRUE(seg.run(plain, cv::Mat(), ofPlain).ok());
    ASSERT_TRUE(seg.run(shaded, cv::Mat(), unshadedOut).ok());
    seg.setShading(shading);
    EXPECT_TRUE(seg.hasShading());
    ASSERT_TRUE(seg.run(shaded, cv::Mat(), withMap).ok());
    EXPECT_GT(metrics::compare(withMap.mask, ofPlain.mask, cv::Mat()).dice, 0.99);
    EXPECT_LT(metrics::compare(unshadedOut.mask, ofPlain.mask, cv::Mat()).dice, 0.8);
    EXPECT_EQ(withMap.graph.branches.size(), ofPlain.graph.branches.size());
    // 8-bit input is divided as the segmenter reads it (0..1).
    cv::Mat1b shaded8;
    shaded.convertTo(shaded8, CV_8U, 255.0);
    SegmentationResult of8;
    ASSERT_TRUE(seg.run(shaded8, cv::Mat(), of8).ok());
    EXPECT_GT(metrics::compare(of8.mask, ofPlain.mask, cv::Mat()).dice, 0.95);
    // A map of another size is bad input naming both sizes; an empty map clears it.
    seg.setShading(cv::Mat1f(100, 100, 1.f));
    const Status wrong = seg.run(shaded, cv::Mat(), withMap);
    ASSERT_FALSE(wrong.ok());
    EXPECT_EQ(wrong.error().kind, ErrorKind::BadInput);
    EXPECT_NE(wrong.error().message.find("100x100"), std::string::npos) << wrong.error().message;
    EXPECT_NE(wrong.error().message.find("320x240"), std::string::npos) << wrong.error().message;
    seg.setShading(cv::Mat1f());
    EXPECT_FALSE(seg.hasShading());
    SegmentationResult again;
    ASSERT_TRUE(seg.run(shaded, cv::Mat(), again).ok());
    EXPECT_EQ(cv::countNonZero(again.mask != unshadedOut.mask), 0);
}

TEST(Segmenter, StageTimesAreMeasured) {
    synthetic::Scene s;
    s.size = {320, 240};
    const auto r = synthetic::render(s, {synthetic::straight({160, 120}, 30, 500, 8, 0.25f)});
    Segmenter seg(syntheticParams());
    SegmentationResult out;
    ASSERT_TRUE(seg.run(r.image, cv::Mat(), out).ok());
    double sum = 0;
    for (double t : out.timing.ms) {
        EXPECT_GE(t, 0.0);
        sum += t;
    }
    EXPECT_GT(out.timing.totalMs, 0.0);
    EXPECT_LE(sum, out.timing.totalMs + 1e-6);
}

} // namespace
} // namespace vl::segmentation
