// What the daemon projects while a simulated hand moves off its skin scan (sequence_replay.h):
// the last 3D veins followed by the tracker, against the 2D plane overlay it drew before. A
// short full-size sequence of a moving hand is rendered once for the suite (~20 s).
#include <cstdio>

#include <gtest/gtest.h>

#include "daemon/config/config_loader.h"
#include "tests/stereo/sequence_replay.h"
#include "tests/support/test_support.h"

namespace vl::stereo_test {
namespace {

struct Replays {
    std::vector<ReplayedFrame> tracked;  // the shipped configuration
    std::vector<ReplayedFrame> followed; // stereo.track_max_frames_off_scan = 0: the 2D overlay
    std::vector<ReplayedFrame> plane;    // ... with pipeline.overlay_2d_follow_max_shift_px = 0
};

// Seed 12 moving at 10 frames a second (3-4 px between frames; the daemon sees 30): the hand
// leaves its scan (SkinFit's 3 px) after the first frame and moves ~3 mm in the 8 frames.
const Replays& replays() {
    static const Replays r = [] {
        Replays out;
        sim::CaptureSpec spec;
        spec.seed = 12;
        spec.frames = 8;
        spec.fps = 10;
        spec.motion = "moving";
        const auto loaded =
            config::loadConfig((test::sourceDir() / "config" / "veinlight.toml").string());
        EXPECT_TRUE(loaded.ok());
        config::Config followed = loaded.config;
        followed.stereo.track.maxFramesOffScan = 0;
        config::Config planeOnly = followed;
        planeOnly.pipeline.overlay2dFollowMaxShiftPx = 0;
        auto replayed = renderAndReplay(spec, {loaded.config, followed, planeOnly});
        EXPECT_TRUE(replayed.ok()) << replayed.error().message;
        if (loaded.ok() && replayed) {
            out.tracked = std::move((*replayed)[0]);
            out.followed = std::move((*replayed)[1]);
            out.plane = std::move((*replayed)[2]);
        }
        return out;
    }();
    return r;
}

struct Means {
    int frames = 0;
    double precision = 0, recall = 0;
};
Means offScan(const std::vector<ReplayedFrame>& frames) {
    Means m;
    for (const ReplayedFrame& f : frames)
        if (!f.onScan) {
            ++m.frames;
            m.precision += f.figures.drawnWithin1px;
            m.recall += f.figures.centreDrawnWithin2px;
        }
    if (m.frames) {
        m.precision /= m.frames;
        m.recall /= m.frames;
    }
    return m;
}

TEST(MovingHand, OffItsScanTheVeinsAreFollowedIn3dAsWellAsOnIt) {
    const Replays& r = replays();
    ASSERT_EQ(r.tracked.size(), 8u);
    ASSERT_TRUE(r.tracked[0].onScan);
    EXPECT_TRUE(r.tracked[0].result.stereo);
    EXPECT_FALSE(r.tracked[0].result.tracked);
    const ReplayedFrame& still = r.tracked[0];
    for (const ReplayedFrame& f : r.tracked) {
        if (f.onScan)
            continue;
        EXPECT_TRUE(f.result.stereo && f.result.tracked) << "frame " << f.frame;
        EXPECT_FALSE(f.result.fallback) << "frame " << f.frame << ": " << f.result.fallbackReason;
        // As good as the frame the veins were reconstructed in (seed 12 measured 0.908 / 0.938
        // there and 0.907-0.910 / 0.934-0.939 in every moved frame).
        EXPECT_GT(f.figures.drawnWithin1px, still.figures.drawnWithin1px - 0.03)
            << "frame " << f.frame;
        EXPECT_GT(f.figures.centreDrawnWithin2px, still.figures.centreDrawnWithin2px - 0.03)
            << "frame " << f.frame;
    }
    EXPECT_GE(offScan(r.tracked).frames, 6) << "the hand should have left its scan";
}

TEST(MovingHand, TheTrackedVeinsLieFarNearerTheVeinsThanThe2dPlaneOverlay) {
    const Replays& r = replays();
    ASSERT_EQ(r.plane.size(), 8u);
    for (const ReplayedFrame& f : r.plane)
        if (!f.onScan) {
            EXPECT_TRUE(f.result.fallback) << "frame " << f.frame;
            EXPECT_STREQ(f.result.fallbackReason, "the hand has moved since the skin scan");
        }
    const Means tracked = offScan(r.tracked), plane = offScan(r.plane);
    ASSERT_GT(plane.frames, 0);
    // Measured: 0.908 / 0.937 tracked against the plane overlay's 0.191 / 0.143.
    EXPECT_GT(tracked.precision, plane.precision + 0.15);
    EXPECT_GT(tracked.recall, plane.recall + 0.2);
}

TEST(MovingHand, The2dOverlayThroughTheScannedSkinLiesNearerTheVeinsThanThePlane) {
    const Replays& r = replays();
    ASSERT_EQ(r.followed.size(), 8u);
    for (const ReplayedFrame& f : r.followed)
        if (!f.onScan) {
            EXPECT_TRUE(f.result.fallback && f.result.followed) << "frame " << f.frame;
            EXPECT_FALSE(f.result.stereo) << "frame " << f.frame;
        }
    for (const ReplayedFrame& f : r.plane)
        EXPECT_FALSE(f.result.followed) << "frame " << f.frame;
    const Means tracked = offScan(r.tracked), followed = offScan(r.followed),
                plane = offScan(r.plane);
    ASSERT_GT(followed.frames, 0);
    std::printf(
        "through the scanned skin %.3f / %.3f, the plane %.3f / %.3f, tracked %.3f / %.3f\n",
        followed.precision, followed.recall, plane.precision, plane.recall, tracked.precision,
        tracked.recall);
    // Measured: 0.698 / 0.604 through the scanned skin, 0.191 / 0.143 through the plane; the 3D
    // veins followed by the tracker stay ahead (0.908 / 0.937).
    EXPECT_GT(followed.precision, plane.precision + 0.3);
    EXPECT_GT(followed.recall, plane.recall + 0.3);
    EXPECT_GT(tracked.precision, followed.precision + 0.1);
}

} // namespace
} // namespace vl::stereo_test
