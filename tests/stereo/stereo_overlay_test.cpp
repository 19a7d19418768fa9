// The daemon's 3D overlay (daemon/service/stereo_overlay_pipeline.h) on a synthetic hand: the
// true centrelines drawn as dark, blurred lines into both views of a lit hand. Checks the
// paths the daemon's integration test meets only by chance: the 2D fallback after both views
// were segmented (too few matched points), which draws the left mask rendered from the 3D
// path's graph-only run; and what is drawn when the newest scan found the calibration off.
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "daemon/service/skin_state.h"
#include "daemon/service/stereo_overlay_pipeline.h"
#include "pipeline/render/plane_warp.h"
#include "pipeline/render/surface_warp.h"
#include "tests/stereo/synthetic_hand.h"

namespace vl::service {
namespace {

// A lit hand region with the visible true centrelines as dark lines, blurred like veins.
cv::Mat nirView(const geometry::CameraModel& camera, const sim::ViewCentrelines& lines) {
    cv::Mat1b img(camera.size, uint8_t{8});
    cv::ellipse(img, {img.cols / 2, img.rows / 2}, {img.cols * 2 / 5, img.rows * 2 / 5}, 0, 0, 360,
                cv::Scalar(170), cv::FILLED);
    for (const sim::Centreline2d& c : lines)
        for (size_t k = 1; k < c.size(); ++k)
            if (c[k - 1] && c[k])
                cv::line(img, cv::Point(*c[k - 1]), cv::Point(*c[k]), cv::Scalar(135), 18);
    cv::GaussianBlur(img, img, {0, 0}, 5.0);
    return img;
}

struct Fixture {
    stereo_test::SyntheticHand hand = stereo_test::makeSyntheticHand(1);
    cv::Mat left = nirView(hand.rig.left, hand.left);
    cv::Mat right = nirView(hand.rig.right, hand.right);
    SkinState skin;
    Fixture() {
        skin.scanId = 1;
        skin.model = hand.skin;
    }
    std::unique_ptr<StereoOverlayPipeline> pipeline(int minPairs, int threads) const {
        auto warp = render::buildPlaneWarp(hand.rig, 350.0, 1.0);
        EXPECT_TRUE(warp.ok());
        auto plane = std::make_unique<PlaneOverlayPipeline>(segmentation::SegmentationParams{},
                                                            std::move(*warp));
        auto p = StereoOverlayPipeline::create(hand.rig, {}, {}, minPairs, threads, {},
                                               std::move(plane));
        EXPECT_TRUE(p.ok()) << p.error().message;
        return std::move(*p);
    }
    // A frame of the hand still where `skin` was scanned, with the time for a full
    // reconstruction (not the tracker).
    OverlayContext stillOnTheScan() const {
        OverlayContext ctx;
        ctx.skin = &skin;
        ctx.skinMatchesHand = true;
        ctx.budgetMs = 1000;
        return ctx;
    }
};

TEST(StereoOverlay, TooFewMatchesFallBackToThe2dOverlayOfTheSameSegmentation) {
    const Fixture f;
    for (const int threads : {1, 2}) {
        auto pipeline = f.pipeline(/*minPairs=*/1000000, threads);
        OverlayContext ctx = f.stillOnTheScan();
        cv::Mat frame;
        const auto r = pipeline->process(f.left, f.right, ctx, frame);
        ASSERT_TRUE(r.ok()) << r.error().message;
        EXPECT_TRUE(r->fallback);
        EXPECT_STREQ(r->fallbackReason, "too few matched centreline points");
        EXPECT_FALSE(r->stereo);
        EXPECT_TRUE(r->veinsFound) << "the 2D overlay draws the left view's veins";
        ASSERT_FALSE(frame.empty());
        EXPECT_GT(cv::countNonZero(frame.reshape(1)), 500) << "threads " << threads;
    }
}

TEST(StereoOverlay, WithTheSkinAndEnoughMatchesTheVeinsAreDrawnFrom3d) {
    const Fixture f;
    auto pipeline = f.pipeline(/*minPairs=*/12, 2);
    OverlayContext ctx = f.stillOnTheScan();
    cv::Mat frame;
    const auto r = pipeline->process(f.left, f.right, ctx, frame);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_FALSE(r->fallback) << r->fallbackReason;
    EXPECT_TRUE(r->stereo);
    EXPECT_TRUE(r->veinsFound);
    EXPECT_GT(cv::countNonZero(frame.reshape(1)), 500);
}

// The scan's shading maps reach the segmentation of both views (a map of another size than the
// frames is the error that shows it), and a scan without them segments the frames as they are.
TEST(StereoOverlay, TheScansShadingMapsReachBothViewsSegmentations) {
    for (const int view : {0, 1}) {
        Fixture f;
        f.skin.shading[0] = cv::Mat1f(f.hand.rig.left.size, 1.f);
        f.skin.shading[1] = cv::Mat1f(f.hand.rig.right.size, 1.f);
        f.skin.shading[static_cast<size_t>(view)] = cv::Mat1f(10, 10, 1.f);
        auto pipeline = f.pipeline(/*minPairs=*/12, 2);
        OverlayContext ctx = f.stillOnTheScan();
        cv::Mat frame;
        const auto r = pipeline->process(f.left, f.right, ctx, frame);
        ASSERT_FALSE(r.ok());
        EXPECT_NE(r.error().message.find(view == 0 ? "left view" : "right view"), std::string::npos)
            << r.error().message;
        EXPECT_NE(r.error().message.find("shading map is 10x10"), std::string::npos)
            << r.error().message;
        // The next scan, with maps of the frames' size (ones: the frames as they are), draws.
        f.skin.scanId = 2;
        f.skin.shading[static_cast<size_t>(view)] =
            cv::Mat1f(view == 0 ? f.hand.rig.left.size : f.hand.rig.right.size, 1.f);
        const auto again = pipeline->process(f.left, f.right, ctx, frame);
        ASSERT_TRUE(again.ok()) << again.error().message;
        EXPECT_TRUE(again->stereo) << again->fallbackReason;
    }
}

// With the calibration off, only the warp through the scanned skin may be used: it maps each
// projector pixel to the left pixel that decoded it, whatever the calibration's error.
TEST(StereoOverlay, ACalibrationFoundOffShowsOnlyThe2dOverlayThroughTheScannedSkin) {
    Fixture f;
    auto surface = render::buildSurfaceWarp(f.hand.rig, *f.hand.skin, 350.0, 8);
    ASSERT_TRUE(surface.ok()) << surface.error().message;
    f.skin.surfaceWarp = std::make_shared<const render::PlaneWarp>(std::move(*surface));
    auto pipeline = f.pipeline(/*minPairs=*/12, 1);
    OverlayContext ctx = f.stillOnTheScan();
    ctx.calibrationHolds = false;
    cv::Mat frame;
    auto r = pipeline->process(f.left, f.right, ctx, frame);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_FALSE(r->stereo) << "no 3D veins on a calibration found off";
    EXPECT_TRUE(r->fallback);
    EXPECT_FALSE(r->withheld);
    EXPECT_STREQ(r->fallbackReason, "the calibration does not hold (see the skin scan's log line)");
    EXPECT_TRUE(r->veinsFound);
    EXPECT_GT(cv::countNonZero(frame.reshape(1)), 500);
}

TEST(StereoOverlay, ACalibrationFoundOffShowsNothingOnceTheHandIsOffTheScannedSkin) {
    Fixture f;
    auto surface = render::buildSurfaceWarp(f.hand.rig, *f.hand.skin, 350.0, 8);
    ASSERT_TRUE(surface.ok());
    f.skin.surfaceWarp = std::make_shared<const render::PlaneWarp>(std::move(*surface));
    auto plane = render::buildPlaneWarp(f.hand.rig, 350.0, 1.0);
    ASSERT_TRUE(plane.ok());
    f.skin.planeWarp = std::make_shared<const render::PlaneWarp>(std::move(*plane));
    auto pipeline = f.pipeline(/*minPairs=*/12, 1);
    auto planeOnly = std::make_unique<PlaneOverlayPipeline>(
        segmentation::SegmentationParams{},
        std::move(*render::buildPlaneWarp(f.hand.rig, 350.0, 1.0)));
    OverlayContext moved; // the hand has moved off the scan: only the planes are left
    moved.skin = &f.skin;
    moved.skinMatchesHand = false;
    moved.calibrationHolds = false;
    OverlayContext noSkin; // a scan that found the calibration off but built no skin
    noSkin.calibrationHolds = false;
    for (const OverlayContext* ctx : {&moved, &noSkin})
        for (OverlayPipeline* p : {static_cast<OverlayPipeline*>(pipeline.get()),
                                   static_cast<OverlayPipeline*>(planeOnly.get())}) {
            cv::Mat frame(f.hand.rig.projector->size, CV_8UC3, cv::Scalar::all(255));
            auto r = p->process(f.left, f.right, *ctx, frame);
            ASSERT_TRUE(r.ok()) << r.error().message;
            EXPECT_TRUE(r->withheld) << p->name();
            EXPECT_FALSE(r->veinsFound);
            EXPECT_FALSE(r->stereo);
            EXPECT_STREQ(r->fallbackReason,
                         "the calibration does not hold and the hand is not on a scanned skin");
            EXPECT_EQ(cv::countNonZero(frame.reshape(1)), 0) << "the frame is black";
        }
    // The same hand with the calibration holding: the plane overlay is drawn.
    moved.calibrationHolds = true;
    cv::Mat frame;
    auto r = planeOnly->process(f.left, f.right, moved, frame);
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->withheld);
    EXPECT_TRUE(r->veinsFound);
}

// The synthetic hand's visible centrelines after a rigid motion of the hand (left camera frame).
sim::ViewCentrelines movedLines(const stereo_test::SyntheticHand& hand,
                                const geometry::RigidTransform& motion, bool right) {
    const sim::ViewCentrelines& seen = right ? hand.right : hand.left;
    sim::ViewCentrelines out(seen.size());
    for (size_t v = 0; v < seen.size() && v < hand.veins.size(); ++v) {
        out[v].resize(seen[v].size());
        for (size_t k = 0; k < seen[v].size(); ++k)
            if (seen[v][k]) {
                const cv::Vec3d p = motion.apply(hand.veins[v].points[k]);
                out[v][k] = right ? hand.rig.right.project(hand.rig.leftToRight.apply(p))
                                  : hand.rig.left.project(p);
            }
    }
    return out;
}

// Share of the true centreline (moved by `motion`) drawn within 2 px in the projector frame.
double projectorCentreDrawn(const stereo_test::SyntheticHand& hand,
                            const geometry::RigidTransform& motion, const cv::Mat& frame) {
    cv::Mat gray, notDrawn, dist;
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    notDrawn = gray == 0;
    cv::distanceTransform(notDrawn, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    int n = 0, drawn = 0;
    for (size_t v = 0; v < hand.left.size() && v < hand.veins.size(); ++v)
        for (size_t k = 0; k < hand.left[v].size(); ++k) {
            if (!hand.left[v][k] || v >= hand.right.size() || !hand.right[v][k])
                continue;
            const cv::Point2d q = hand.rig.projector->project(
                hand.rig.leftToProjector->apply(motion.apply(hand.veins[v].points[k])));
            const cv::Point p(static_cast<int>(std::lround(q.x)),
                              static_cast<int>(std::lround(q.y)));
            if (p.x < 0 || p.y < 0 || p.x >= dist.cols || p.y >= dist.rows)
                continue;
            ++n;
            drawn += dist.at<float>(p) <= 2.0f;
        }
    return n ? static_cast<double>(drawn) / n : 0.0;
}

// Once the hand has moved off its scan, the last 3D veins are moved with it by the tracker (and
// drawn where the moved veins are), until TrackParams::maxFramesOffScan; with 0 the 2D overlay
// is drawn as soon as the hand moves.
TEST(StereoOverlay, AHandMovedOffItsScanIsFollowedIn3dByTheTracker) {
    const Fixture f;
    for (const int offScanFrames : {300, 0}) {
        stereo::StereoParams params;
        params.track.maxFramesOffScan = offScanFrames;
        auto plane = std::make_unique<PlaneOverlayPipeline>(
            segmentation::SegmentationParams{},
            std::move(*render::buildPlaneWarp(f.hand.rig, 350.0, 1.0)));
        auto made =
            StereoOverlayPipeline::create(f.hand.rig, {}, params, 12, 1, {}, std::move(plane));
        ASSERT_TRUE(made.ok()) << made.error().message;
        StereoOverlayPipeline& pipeline = **made;
        cv::Mat frame;
        auto r = pipeline.process(f.left, f.right, f.stillOnTheScan(), frame);
        ASSERT_TRUE(r.ok()) << r.error().message;
        ASSERT_TRUE(r->stereo && !r->tracked) << r->fallbackReason;
        OverlayContext moved = f.stillOnTheScan();
        moved.skinMatchesHand = false;
        // 0.4 mm and 0.1 degree a frame across and along the hand: 4 mm by the last.
        for (int step = 1; step <= 10; ++step) {
            const double a = step * 0.1 * CV_PI / 180.0;
            const geometry::RigidTransform motion{
                cv::Matx33d(std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1),
                cv::Vec3d(0.3 * step, 0.25 * step, 0)};
            const cv::Mat left = nirView(f.hand.rig.left, movedLines(f.hand, motion, false));
            const cv::Mat right = nirView(f.hand.rig.right, movedLines(f.hand, motion, true));
            r = pipeline.process(left, right, moved, frame);
            ASSERT_TRUE(r.ok()) << r.error().message;
            if (offScanFrames == 0) {
                EXPECT_TRUE(r->fallback);
                EXPECT_STREQ(r->fallbackReason, "the hand has moved since the skin scan");
                continue;
            }
            ASSERT_TRUE(r->stereo && r->tracked) << "step " << step << ": " << r->fallbackReason;
            EXPECT_FALSE(r->fallback);
            EXPECT_GT(projectorCentreDrawn(f.hand, motion, frame), 0.8) << "step " << step;
            if (step == 10) {
                EXPECT_LT(projectorCentreDrawn(f.hand, {}, frame), 0.5)
                    << "the veins are drawn where they are now, not where they were scanned";
            }
        }
    }
}

// A skin that arrives after the hand has moved (while its scan was decoded): the veins are
// reconstructed from the pair taken before the scan and followed into the frame, drawn where they
// are now - once per scan, and only with that pair; a hand moved further than the tracker
// reaches gets the 2D overlay, never veins drawn where they were.
TEST(StereoOverlay, ASkinThatArrivesAfterTheHandMovedIsFollowedFromItsScansPair) {
    const Fixture f;
    // 4 mm and 1 degree since the scan.
    const double a = 1.0 * CV_PI / 180.0;
    const geometry::RigidTransform motion{
        cv::Matx33d(std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1),
        cv::Vec3d(3.0, 2.5, 0)};
    const cv::Mat left = nirView(f.hand.rig.left, movedLines(f.hand, motion, false));
    const cv::Mat right = nirView(f.hand.rig.right, movedLines(f.hand, motion, true));
    OverlayContext arrived = f.stillOnTheScan();
    arrived.skinMatchesHand = false;
    cv::Mat frame;
    {
        auto pipeline = f.pipeline(12, 1);
        auto r = pipeline->process(left, right, arrived, frame);
        ASSERT_TRUE(r.ok()) << r.error().message;
        EXPECT_TRUE(r->fallback) << "without the scan's pair";
        EXPECT_STREQ(r->fallbackReason, "the hand has moved since the skin scan");
    }
    arrived.scanLeft = &f.left;
    arrived.scanRight = &f.right;
    auto pipeline = f.pipeline(12, 1);
    auto r = pipeline->process(left, right, arrived, frame);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_TRUE(r->stereo && r->tracked && r->offScan) << r->fallbackReason;
    EXPECT_TRUE(r->fromScanPair);
    EXPECT_GT(projectorCentreDrawn(f.hand, motion, frame), 0.8);
    EXPECT_LT(projectorCentreDrawn(f.hand, {}, frame), 0.5) << "drawn where the veins are now";
    // Followed on from there like any frame off the scan.
    r = pipeline->process(left, right, arrived, frame);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->stereo && r->tracked && r->offScan) << r->fallbackReason;
    EXPECT_FALSE(r->fromScanPair);

    // 30 mm away: beyond the tracker's reach.
    const geometry::RigidTransform far{cv::Matx33d::eye(), cv::Vec3d(30, 0, 0)};
    const cv::Mat farLeft = nirView(f.hand.rig.left, movedLines(f.hand, far, false));
    const cv::Mat farRight = nirView(f.hand.rig.right, movedLines(f.hand, far, true));
    auto fresh = f.pipeline(12, 1);
    r = fresh->process(farLeft, farRight, arrived, frame);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->fallback) << "veins drawn " << projectorCentreDrawn(f.hand, far, frame);
    // Tried once per scan: the next frame does not reconstruct the scan's pair again.
    r = fresh->process(left, right, arrived, frame);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->fallback);
}

// The left pixel the warp reads for projector pixel (u, v): map1 + map2's 1/32 px fraction.
cv::Point2d warpSource(const render::PlaneWarp& warp, int u, int v) {
    const cv::Vec2s whole = warp.map1.at<cv::Vec2s>(v, u);
    const int fraction = warp.map2.at<uint16_t>(v, u);
    return {whole[0] + (fraction % 32) / 32.0, whole[1] + (fraction / 32) / 32.0};
}

// The plane warp is cut exactly at a coarse grid of projector pixels and interpolated between
// (grid_map.h): every pixel must still read the left pixel its own ray gives, to within the
// maps' 1/32 px fixed point, across the frame and its distorted corners.
TEST(PlaneWarpGrid, EveryPixelReadsWhereItsOwnRayMeetsThePlane) {
    const stereo_test::SyntheticHand hand = stereo_test::makeSyntheticHand(1);
    constexpr double kDistance = 350.0;
    auto plane = render::buildPlaneWarp(hand.rig, kDistance, 1.0);
    ASSERT_TRUE(plane.ok());
    const geometry::CameraModel& proj = *hand.rig.projector;
    const geometry::RigidTransform projToLeft = hand.rig.leftToProjector->inverse();
    double worst = 0;
    int checked = 0;
    for (int v = 0; v < proj.size.height; v += 7)
        for (int u = 0; u < proj.size.width; u += 5) {
            const cv::Point2d n = proj.undistort(cv::Point2d(u, v));
            const cv::Vec3d dir = projToLeft.R * cv::Vec3d(n.x, n.y, 1.0);
            const cv::Vec3d x = projToLeft.t + ((kDistance - projToLeft.t[2]) / dir[2]) * dir;
            const cv::Point2d exact = hand.rig.left.project(x);
            worst = std::max(worst, cv::norm(warpSource(*plane, u, v) - exact));
            ++checked;
        }
    EXPECT_GT(checked, 20000);
    EXPECT_LT(worst, 0.03) << "px"; // 1/32 px rounding: up to 0.022 px
}

// The 2D overlay draws the left view's veins as bands along their centrelines (a fraction of
// their width) rather than their mask, which follows the blurred shadow: its pixels lie nearer
// the true veins in the projector's frame, and it still covers them.
TEST(PlaneOverlay, TheCentrelineBandLiesNearerTheVeinsThanTheMask) {
    Fixture f;
    auto surface = render::buildSurfaceWarp(f.hand.rig, *f.hand.skin, 350.0, 8, nullptr, 2.0);
    ASSERT_TRUE(surface.ok()) << surface.error().message;
    f.skin.surfaceWarp = std::make_shared<const render::PlaneWarp>(std::move(*surface));
    // The true centrelines in the projector's frame, and every pixel's distance to them.
    const geometry::CameraModel& proj = *f.hand.rig.projector;
    cv::Mat1b truth(proj.size, uint8_t{255});
    for (size_t v = 0; v < f.hand.veins.size(); ++v)
        for (size_t k = 1; k < f.hand.veins[v].points.size(); ++k) {
            if (!f.hand.left[v][k - 1] || !f.hand.left[v][k])
                continue;
            const auto at = [&](size_t i) {
                return proj.project(f.hand.rig.leftToProjector->apply(f.hand.veins[v].points[i]));
            };
            cv::line(truth, cv::Point(at(k - 1)), cv::Point(at(k)), 0, 1);
        }
    cv::Mat1f distance;
    cv::distanceTransform(truth, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    const auto score = [&](double widthScale) {
        auto warp = render::buildPlaneWarp(f.hand.rig, 350.0, 1.0);
        EXPECT_TRUE(warp.ok());
        render::CenterlineBandParams band;
        band.widthScale = widthScale;
        PlaneOverlayPipeline overlay(segmentation::SegmentationParams{}, std::move(*warp), band);
        EXPECT_EQ(overlay.drawsMask(), widthScale == 0.0);
        cv::Mat frame;
        const auto r = overlay.process(f.left, f.right, f.stillOnTheScan(), frame);
        EXPECT_TRUE(r.ok() && r->veinsFound);
        cv::Mat1b drawn;
        cv::extractChannel(frame, drawn, 1);
        double sum = 0;
        int n = 0;
        for (int y = 0; y < drawn.rows; ++y)
            for (int x = 0; x < drawn.cols; ++x)
                if (drawn(y, x) > 127) {
                    sum += distance(y, x);
                    ++n;
                }
        return std::pair<double, int>(n ? sum / n : 1e9, n);
    };
    const auto [bandDistance, bandPixels] = score(0.6);
    const auto [maskDistance, maskPixels] = score(0.0);
    EXPECT_GT(bandPixels, 1000);
    EXPECT_LT(bandPixels, maskPixels);
    EXPECT_LT(bandDistance, 0.75 * maskDistance)
        << "mean distance of the drawn pixels to the true veins, projector px";
}

// Once the hand has moved off its scan and no 3D veins follow it, the 2D overlay still goes
// through the scanned skin while the hand's shift is within overlay_2d_follow_max_shift_px: a
// translation moves the veins in the left view and the skin in the projector alike, so the moved
// veins are drawn where they now are, better than through the plane. Beyond the shift, the
// plane; with the calibration off, nothing.
TEST(PlaneOverlay, AHandOffItsScanIsDrawnThroughItsSkinWithinTheShift) {
    Fixture f;
    auto surface = render::buildSurfaceWarp(f.hand.rig, *f.hand.skin, 350.0, 8, nullptr, 2.0);
    ASSERT_TRUE(surface.ok()) << surface.error().message;
    f.skin.surfaceWarp = std::make_shared<const render::PlaneWarp>(std::move(*surface));
    auto plane = render::buildPlaneWarp(f.hand.rig, 350.0, 1.0);
    ASSERT_TRUE(plane.ok());
    f.skin.planeWarp = std::make_shared<const render::PlaneWarp>(std::move(*plane));
    const geometry::RigidTransform moved{cv::Matx33d::eye(), cv::Vec3d(3, -2, 0)};
    const cv::Mat left = nirView(f.hand.rig.left, movedLines(f.hand, moved, false));
    const cv::Mat right = nirView(f.hand.rig.right, movedLines(f.hand, moved, true));
    // The hand's shift in the left view, as the worker's global shift measures it.
    cv::Point2d shift(0, 0);
    int n = 0;
    for (const auto& vein : f.hand.veins)
        for (const cv::Vec3d& p : vein.points) {
            shift += f.hand.rig.left.project(moved.apply(p)) - f.hand.rig.left.project(p);
            ++n;
        }
    ASSERT_GT(n, 0);
    shift *= 1.0 / n;
    ASSERT_GT(cv::norm(shift), 10.0) << "off its scan";
    OverlayContext context;
    context.skin = &f.skin;
    context.skinMatchesHand = false;
    context.handShiftPx = shift;
    const auto drawn = [&](double followMaxShiftPx, const OverlayContext& ctx, bool& followed,
                           bool& withheld) {
        auto warp = render::buildPlaneWarp(f.hand.rig, 350.0, 1.0);
        EXPECT_TRUE(warp.ok());
        PlaneOverlayPipeline overlay(segmentation::SegmentationParams{}, std::move(*warp), {},
                                     followMaxShiftPx);
        cv::Mat frame(f.hand.rig.projector->size, CV_8UC3);
        const auto r = overlay.process(left, right, ctx, frame);
        EXPECT_TRUE(r.ok());
        followed = r && r->followed;
        withheld = r && r->withheld;
        return projectorCentreDrawn(f.hand, moved, frame);
    };
    bool followed = false, withheld = false;
    const double throughSkin = drawn(80.0, context, followed, withheld);
    EXPECT_TRUE(followed);
    const double throughPlane = drawn(0.0, context, followed, withheld);
    EXPECT_FALSE(followed);
    std::printf(
        "moved hand's centreline drawn within 2 px: through the skin %.3f, the plane %.3f\n",
        throughSkin, throughPlane);
    // Measured: 0.957 through the skin, 0.641 through the plane (3 mm right, 2 mm up).
    EXPECT_GT(throughSkin, 0.8);
    EXPECT_GT(throughSkin, throughPlane + 0.1);
    (void)drawn(0.5 * cv::norm(shift), context, followed, withheld);
    EXPECT_FALSE(followed) << "beyond the shift: the plane";
    OverlayContext calibrationOff = context;
    calibrationOff.calibrationHolds = false;
    (void)drawn(80.0, calibrationOff, followed, withheld);
    EXPECT_TRUE(withheld) << "only the scan's own correspondences, and the hand is off them";
}

// Warped through the skin at the veins' depth, a vein the left camera sees is drawn over the
// vein itself: for each true centreline point, the projector pixel that looks at it reads the
// left pixel that sees it. At the skin the projector's and the camera's different viewpoints
// put it a millimetre or more off; the difference grows with the depth.
TEST(SurfaceWarpDepth, AVeinThatDeepUnderTheSkinIsDrawnOverItself) {
    const stereo_test::SyntheticHand hand = stereo_test::makeSyntheticHand(2);
    const geometry::CameraModel& proj = *hand.rig.projector;
    std::vector<double> atSkin, atDepth;
    for (const double below : {0.0, 2.0}) {
        auto warp = render::buildSurfaceWarp(hand.rig, *hand.skin, 350.0, 8, nullptr, below);
        ASSERT_TRUE(warp.ok()) << warp.error().message;
        for (size_t v = 0; v < hand.veins.size(); ++v)
            for (size_t k = 0; k < hand.veins[v].points.size(); ++k) {
                const double depth = hand.veins[v].depthMm[k];
                if (!hand.left[v][k] || depth < 1.5 || depth > 2.5)
                    continue; // veins about 2 mm deep only
                const cv::Vec3d x = hand.veins[v].points[k];
                const cv::Point2d p = proj.project(hand.rig.leftToProjector->apply(x));
                const int u = cvRound(p.x), w = cvRound(p.y);
                if (u < 0 || w < 0 || u >= proj.size.width || w >= proj.size.height)
                    continue;
                // The source of the projector pixel itself (the maps' own rounding aside).
                const double err = cv::norm(warpSource(*warp, u, w) - *hand.left[v][k]);
                (below > 0 ? atDepth : atSkin).push_back(err);
            }
    }
    ASSERT_GT(atDepth.size(), 50u);
    const auto median = [](std::vector<double> e) {
        std::nth_element(e.begin(), e.begin() + static_cast<long>(e.size() / 2), e.end());
        return e[e.size() / 2];
    };
    // The rounding to the projector pixel alone moves the source by about half a pixel (0.6
    // here); at the skin it is 3.0.
    EXPECT_LT(median(atDepth), 1.0) << "left px";
    EXPECT_GT(median(atSkin), median(atDepth) + 2.0) << "left px";
}

// The 2D overlay remaps only the projector tiles whose source holds some of the mask; the
// frame must be the whole-frame remap's, pixel for pixel, through either warp and whatever
// the mask: veins inside, across the image's edges, none, all.
TEST(PlaneWarpDrawing, TheTilesWithVeinsGiveTheWholeFrameRemapsPixels) {
    const stereo_test::SyntheticHand hand = stereo_test::makeSyntheticHand(1);
    auto plane = render::buildPlaneWarp(hand.rig, 350.0, 1.0);
    auto surface = render::buildSurfaceWarp(hand.rig, *hand.skin, 350.0, 8);
    ASSERT_TRUE(plane.ok() && surface.ok());
    const cv::Size size = hand.rig.left.size;
    std::vector<cv::Mat1b> masks;
    cv::RNG rng(3);
    for (int k = 0; k < 4; ++k) {
        cv::Mat1b m(size, uint8_t{0});
        for (int n = rng.uniform(1, 6); n > 0; --n)
            cv::line(m, {rng.uniform(-50, size.width + 50), rng.uniform(-50, size.height + 50)},
                     {rng.uniform(-50, size.width + 50), rng.uniform(-50, size.height + 50)}, 255,
                     rng.uniform(1, 25));
        masks.push_back(m);
    }
    cv::Mat1b single(size, uint8_t{0});
    single(size.height / 2, size.width / 3) = 255; // one pixel: found through its block
    masks.push_back(single);
    masks.emplace_back(size, uint8_t{0});
    masks.emplace_back(size, uint8_t{255});
    const cv::Scalar colour(0, 255, 40);
    for (const render::PlaneWarp* warp : {&*plane, &*surface}) {
        ASSERT_FALSE(warp->tileSources.empty());
        render::WarpScratch scratch;
        for (size_t k = 0; k < masks.size(); ++k) {
            cv::Mat frame(warp->projectorSize, CV_8UC3, cv::Scalar::all(77)); // stale content
            render::drawWarped(*warp, masks[k], colour, scratch, frame);
            cv::Mat1b remapped;
            cv::remap(masks[k], remapped, warp->map1, warp->map2, cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, 0);
            cv::Mat expected(warp->projectorSize, CV_8UC3);
            for (int y = 0; y < expected.rows; ++y)
                for (int x = 0; x < expected.cols; ++x) {
                    const int a = remapped(y, x);
                    expected.at<cv::Vec3b>(y, x) = {static_cast<uint8_t>(a * 0 / 255),
                                                    static_cast<uint8_t>(a * 255 / 255),
                                                    static_cast<uint8_t>(a * 40 / 255)};
                }
            cv::Mat diff;
            cv::absdiff(frame, expected, diff);
            EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0)
                << "mask " << k << ", " << (warp == &*plane ? "plane" : "surface") << " warp";
            if (k == 4) {
                EXPECT_GT(cv::countNonZero(frame.reshape(1)), 0) << "the single pixel is drawn";
            }
        }
    }
}

} // namespace
} // namespace vl::service
