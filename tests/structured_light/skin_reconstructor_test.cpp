// Reconstruction of synthetic scans of known surfaces with a known rig (small images: fast).
// The full-size accuracy figures are in skin_accuracy_test.cpp (label slow).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

#include <gtest/gtest.h>

#include "pipeline/structured_light/gray_code_decoder.h"
#include "pipeline/structured_light/skin_reconstructor.h"
#include "pipeline/structured_light/skin_scanner.h"
#include "tests/structured_light/synthetic_scan.h"

namespace vl::structured_light {
namespace {

const cv::Size kCamera(400, 320);

struct Scan {
    geometry::Rig rig;
    GrayCodeLayout layout;
    DecodedView left, right;
};

Scan scanOf(const test::Surface& surface, int pixelsPerCode = 2) {
    Scan s{test::syntheticRig(kCamera), {}, {}, {}};
    s.layout = GrayCodeLayout(s.rig.projector->size, pixelsPerCode);
    test::SyntheticOptions o;
    o.blurSigmaPx = 0.7;
    const auto left =
        test::renderSequence(s.layout, kCamera, test::rigMapping(s.rig, false, surface), o);
    o.seed = 7;
    const auto right =
        test::renderSequence(s.layout, kCamera, test::rigMapping(s.rig, true, surface), o);
    GrayCodeDecoder decoder(s.layout, DecoderParams{});
    EXPECT_TRUE(decoder.decode(left, s.left).ok());
    EXPECT_TRUE(decoder.decode(right, s.right).ok());
    return s;
}

double median(std::vector<double> v) {
    if (v.empty())
        return 0;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
}

TEST(SkinReconstructor, TiltedPlanesAreFlatAndInPlace) {
    for (const double tiltDeg : {0.0, 30.0}) {
        const double a = tiltDeg * std::numbers::pi / 180;
        const cv::Vec3d n(std::sin(a), 0, -std::cos(a)), p0(0, 0, 350);
        Scan s = scanOf(test::planeSurface(p0, n));
        SkinReconstructor rec(s.rig, s.layout.columns(), s.layout.rows(), ReconstructionParams{});
        SkinCloud cloud;
        ASSERT_TRUE(rec.reconstruct(&s.left, &s.right, cloud).ok());
        EXPECT_GT(cloud.stats.leftPoints, 0.95 * s.left.stats.decodedPixels) << tiltDeg;
        EXPECT_GT(cloud.stats.checked, 0.5 * cloud.stats.leftPoints) << tiltDeg;
        double sum = 0, sum2 = 0, worst = 0;
        for (const auto& q : cloud.points) {
            const double d = (cv::Vec3d(q.x, q.y, q.z) - p0).dot(n);
            sum += d;
            sum2 += d * d;
            worst = std::max(worst, std::abs(d));
        }
        const double count = static_cast<double>(cloud.points.size());
        // 0.5 mm camera pixels here; the full-size figure is about five times better.
        EXPECT_LT(std::abs(sum / count), 0.05) << "bias at " << tiltDeg << " deg";
        EXPECT_LT(std::sqrt(sum2 / count), 0.15) << "RMS at " << tiltDeg << " deg";
        EXPECT_LT(worst, 1.5) << tiltDeg;
    }
}

TEST(SkinReconstructor, SphereWithEachPathAlone) {
    const cv::Vec3d centre(5, 0, 400);
    const double radius = 60;
    Scan s = scanOf(test::sphereSurface(centre, radius));
    const auto errors = [&](const SkinCloud& c) {
        std::vector<double> e;
        for (const auto& q : c.points)
            e.push_back(std::abs(cv::norm(cv::Vec3d(q.x, q.y, q.z) - centre) - radius));
        return e;
    };
    ReconstructionParams both, projectorOnly, stereoOnly, perPixel;
    projectorOnly.useStereo = false;
    stereoOnly.useProjector = false;
    perPixel.stereoPerPixel = true;
    // Share of the decoded left pixels each path gives a point: stereo alone only where the
    // right camera sees the same spot.
    for (const auto& [name, params, share] :
         {std::tuple{"both", both, 0.95}, std::tuple{"projector", projectorOnly, 0.95},
          std::tuple{"stereo", stereoOnly, 0.85}, std::tuple{"per-pixel", perPixel, 0.95}}) {
        SkinReconstructor rec(s.rig, s.layout.columns(), s.layout.rows(), params);
        SkinCloud cloud;
        ASSERT_TRUE(rec.reconstruct(&s.left, &s.right, cloud).ok()) << name;
        const auto e = errors(cloud);
        ASSERT_FALSE(e.empty()) << name;
        EXPECT_GT(cloud.stats.leftPoints, share * s.left.stats.decodedPixels) << name;
        EXPECT_LT(median(e), 0.1) << name;
        EXPECT_LT(*std::max_element(e.begin(), e.end()), 2.0) << name;
    }
}

TEST(SkinReconstructor, WrongCodesAreRejected) {
    const cv::Vec3d n(0, 0, -1), p0(0, 0, 350);
    Scan s = scanOf(test::planeSurface(p0, n));
    // A patch of the left view decoded one column stripe off (a classic Gray-code error:
    // internally consistent, so the decoder cannot see it).
    const cv::Rect patch(180, 140, 24, 24);
    for (int y = patch.y; y < patch.br().y; ++y)
        for (int x = patch.x; x < patch.br().x; ++x)
            if (s.left.cell.at<int32_t>(y, x) >= 0) {
                s.left.u.at<float>(y, x) += 8.0f;
                s.left.cell.at<int32_t>(y, x) += 4;
            }
    SkinReconstructor rec(s.rig, s.layout.columns(), s.layout.rows(), ReconstructionParams{});
    SkinCloud cloud;
    ASSERT_TRUE(rec.reconstruct(&s.left, &s.right, cloud).ok());
    int inPatch = 0;
    for (int y = patch.y; y < patch.br().y; ++y)
        for (int x = patch.x; x < patch.br().x; ++x)
            inPatch += !std::isnan(cloud.leftDepth.at<float>(y, x));
    EXPECT_LT(inPatch, patch.area() / 20) << "points from wrong codes survived";
    EXPECT_GT(cloud.stats.rejectedDisagreement + cloud.stats.rejectedEpipolar, patch.area() / 2);
    for (const auto& q : cloud.points)
        EXPECT_LT(std::abs(q.z - 350.0), 1.5);
}

// The halves of a two-thread reconstruction touch disjoint state and are merged in a fixed
// order: the cloud, the depth map and the figures are those of one thread, bit for bit, scan
// after scan (the second scans reuse the tables the first ones left).
TEST(SkinReconstructor, TwoThreadsGiveTheCloudOfOne) {
    Scan s = scanOf(test::sphereSurface({5, 0, 400}, 60));
    const auto sameStats = [](const ReconstructionStats& a, const ReconstructionStats& b) {
        return std::tie(a.leftDecoded, a.leftPoints, a.fused, a.checked, a.projectorOnly,
                        a.stereoOnly, a.rejectedCoarse, a.rejectedEpipolar, a.rejectedDisagreement,
                        a.rejectedIsolated, a.rightOnlyPoints, a.stereoCells) ==
               std::tie(b.leftDecoded, b.leftPoints, b.fused, b.checked, b.projectorOnly,
                        b.stereoOnly, b.rejectedCoarse, b.rejectedEpipolar, b.rejectedDisagreement,
                        b.rejectedIsolated, b.rightOnlyPoints, b.stereoCells);
    };
    const auto sameBits = [](const cv::Mat& a, const cv::Mat& b) {
        return a.size() == b.size() && a.type() == b.type() && a.isContinuous() &&
               b.isContinuous() &&
               std::equal(a.datastart, a.dataend, b.datastart, b.dataend); // NaN-safe
    };
    ReconstructionParams both, projectorOnly, stereoOnly, perPixel;
    projectorOnly.useStereo = false;
    stereoOnly.useProjector = false;
    perPixel.stereoPerPixel = true;
    for (const auto& [name, params, withLeft] :
         {std::tuple{"both", both, true}, std::tuple{"projector", projectorOnly, true},
          std::tuple{"stereo", stereoOnly, true}, std::tuple{"per-pixel", perPixel, true},
          std::tuple{"right only", both, false}}) {
        SkinReconstructor one(s.rig, s.layout.columns(), s.layout.rows(), params);
        SkinReconstructor two(s.rig, s.layout.columns(), s.layout.rows(), params);
        const DecodedView* left = withLeft ? &s.left : nullptr;
        for (int pass = 0; pass < 2; ++pass) {
            SkinCloud a, b;
            ASSERT_TRUE(one.reconstruct(left, &s.right, a, 1).ok()) << name;
            ASSERT_TRUE(two.reconstruct(left, &s.right, b, 2).ok()) << name;
            ASSERT_GT(a.points.size(), 1000u) << name;
            ASSERT_EQ(a.points.size(), b.points.size()) << name;
            EXPECT_TRUE(std::equal(a.points.begin(), a.points.end(), b.points.begin()))
                << name << ", pass " << pass;
            EXPECT_TRUE(sameBits(a.leftDepth, b.leftDepth)) << name << ", pass " << pass;
            EXPECT_TRUE(sameStats(a.stats, b.stats)) << name << ", pass " << pass;
        }
    }
}

// One reconstructor through scans of different kinds (with and without the left view) gives
// what a fresh one gives each time: nothing of a scan leaks into the next.
TEST(SkinReconstructor, ScansOfDifferentKindsDoNotLeak) {
    Scan s = scanOf(test::sphereSurface({5, 0, 400}, 60));
    SkinReconstructor reused(s.rig, s.layout.columns(), s.layout.rows(), ReconstructionParams{});
    SkinCloud b;
    const DecodedView* const kinds[] = {&s.left, nullptr, &s.left};
    for (const DecodedView* left : kinds) {
        SkinReconstructor fresh(s.rig, s.layout.columns(), s.layout.rows(), ReconstructionParams{});
        SkinCloud a;
        ASSERT_TRUE(fresh.reconstruct(left, &s.right, a, 1).ok());
        ASSERT_TRUE(reused.reconstruct(left, &s.right, b, 2).ok());
        ASSERT_EQ(a.points.size(), b.points.size()) << (left ? "with left" : "right only");
        EXPECT_TRUE(std::equal(a.points.begin(), a.points.end(), b.points.begin()));
        EXPECT_EQ(a.stats.leftPoints, b.stats.leftPoints);
        EXPECT_EQ(a.stats.rightOnlyPoints, b.stats.rightOnlyPoints);
    }
}

// A whole scan on two threads (the right view decoded on its own thread, the reconstruction
// split): the cloud and the model of one thread; a bad view is reported the same way.
TEST(SkinScanner, TwoThreadsGiveTheScanOfOne) {
    const geometry::Rig rig = test::syntheticRig(kCamera);
    const GrayCodeLayout layout(rig.projector->size, 2);
    const auto surface = test::sphereSurface({0, 0, 380}, 90);
    test::SyntheticOptions o;
    const auto left =
        test::renderSequence(layout, kCamera, test::rigMapping(rig, false, surface), o);
    o.seed = 3;
    const auto right =
        test::renderSequence(layout, kCamera, test::rigMapping(rig, true, surface), o);
    SkinScanner one(rig, layout, StructuredLightParams{});
    SkinScanner two(rig, layout, StructuredLightParams{});
    for (int pass = 0; pass < 2; ++pass) {
        auto a = one.scan(left, right, 1);
        auto b = two.scan(left, right, 2);
        ASSERT_TRUE(a.ok()) << a.error().message;
        ASSERT_TRUE(b.ok()) << b.error().message;
        ASSERT_GT(one.cloud().points.size(), 10000u);
        EXPECT_TRUE(std::equal(one.cloud().points.begin(), one.cloud().points.end(),
                               two.cloud().points.begin(), two.cloud().points.end()));
        EXPECT_EQ((*a)->validNodes(), (*b)->validNodes());
        EXPECT_GT(two.report().wallMs, 0.0);
        for (int y = 20; y < kCamera.height; y += 37)
            for (int x = 20; x < kCamera.width; x += 41) {
                const auto pa = (*a)->atPixel({double(x), double(y)});
                const auto pb = (*b)->atPixel({double(x), double(y)});
                ASSERT_EQ(pa.has_value(), pb.has_value());
                if (pa) {
                    EXPECT_EQ(pa->point, pb->point);
                }
            }
    }
    // A right view of the wrong size, found on the right view's thread.
    std::vector<cv::Mat> small(right.size());
    for (size_t i = 0; i < right.size(); ++i)
        small[i] = right[i](cv::Rect(0, 0, 200, 160)).clone();
    const auto bad = two.scan(left, small, 2);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().kind, ErrorKind::BadInput);
    EXPECT_NE(bad.error().message.find("right view"), std::string::npos) << bad.error().message;
    // Its decoded() still holds the last good scan's right view; viewDecoded() says so (the
    // daemon's calibration check reads the views of the scan it has just decoded only).
    EXPECT_TRUE(two.viewDecoded(ScanView::Left));
    EXPECT_FALSE(two.viewDecoded(ScanView::Right));
    EXPECT_FALSE(two.decoded(ScanView::Right).empty());
    ASSERT_TRUE(two.scan(left, right, 2).ok());
    EXPECT_TRUE(two.viewDecoded(ScanView::Left) && two.viewDecoded(ScanView::Right))
        << "a successful scan leaves both views readable";
}

TEST(SkinReconstructor, NeedsTheProjectorOrBothViews) {
    geometry::Rig rig = test::syntheticRig(kCamera);
    const GrayCodeLayout layout(rig.projector->size, 2);
    rig.projector.reset();
    rig.leftToProjector.reset();
    SkinReconstructor rec(rig, layout.columns(), layout.rows(), ReconstructionParams{});
    DecodedView view;
    view.u.create(kCamera, CV_32F);
    SkinCloud cloud;
    const auto s = rec.reconstruct(&view, nullptr, cloud);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().kind, ErrorKind::BadInput);
    DecodedView wrongSize;
    wrongSize.u.create(10, 10, CV_32F);
    EXPECT_FALSE(rec.reconstruct(&wrongSize, &view, cloud).ok());
}

} // namespace
} // namespace vl::structured_light
