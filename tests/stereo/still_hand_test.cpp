// What the daemon projects on a hand that rests on its skin scan (sequence_replay.h): each frame
// is a full reconstruction, and the vote over the last frames (render/steady_overlay.h,
// [pipeline] overlay_steady_frames) holds the overlay steady. A short full-size sequence of a
// still hand is rendered once for the suite (~15 s).
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "daemon/config/config_loader.h"
#include "tests/stereo/sequence_replay.h"
#include "tests/support/test_support.h"

namespace vl::stereo_test {
namespace {

struct Replays {
    std::vector<ReplayedFrame> steady;  // the shipped configuration
    std::vector<ReplayedFrame> asDrawn; // pipeline.overlay_steady_frames = 1
};

constexpr int kFrames = 6;

// Seed 14 at rest: only the sensor noise differs from frame to frame.
const Replays& replays() {
    static const Replays r = [] {
        Replays out;
        sim::CaptureSpec spec;
        spec.seed = 14;
        spec.frames = kFrames;
        spec.motion = "still";
        const auto loaded =
            config::loadConfig((test::sourceDir() / "config" / "veinlight.toml").string());
        EXPECT_TRUE(loaded.ok());
        config::Config off = loaded.config;
        off.pipeline.overlaySteadyFrames = 1;
        auto replayed = renderAndReplay(spec, {loaded.config, off});
        EXPECT_TRUE(replayed.ok()) << replayed.error().message;
        if (loaded.ok() && replayed) {
            out.steady = std::move((*replayed)[0]);
            out.asDrawn = std::move((*replayed)[1]);
        }
        return out;
    }();
    return r;
}

struct Means {
    double precision = 0, recall = 0, changed = 0;
};
Means means(const std::vector<ReplayedFrame>& frames) {
    Means m;
    int changedFrames = 0;
    for (const ReplayedFrame& f : frames) {
        m.precision += f.figures.drawnWithin1px;
        m.recall += f.figures.centreDrawnWithin2px;
        if (f.changedShare >= 0) {
            m.changed += f.changedShare;
            ++changedFrames;
        }
    }
    m.precision /= static_cast<double>(frames.size());
    m.recall /= static_cast<double>(frames.size());
    m.changed /= std::max(changedFrames, 1);
    return m;
}

TEST(StillHand, EveryFrameIsAFullReconstructionOnTheScan) {
    const Replays& r = replays();
    ASSERT_EQ(r.steady.size(), static_cast<size_t>(kFrames));
    for (const ReplayedFrame& f : r.steady) {
        EXPECT_TRUE(f.onScan) << "frame " << f.frame;
        EXPECT_TRUE(f.result.stereo && !f.result.tracked && !f.result.fallback)
            << "frame " << f.frame;
    }
    // The first frame has no history: drawn as the pipeline drew it.
    EXPECT_EQ(r.steady[0].figures.drawnPixels, r.asDrawn[0].figures.drawnPixels);
}

TEST(StillHand, TheVoteHoldsTheOverlaySteadyAndNoWorse) {
    const Replays& r = replays();
    ASSERT_EQ(r.steady.size(), static_cast<size_t>(kFrames));
    ASSERT_EQ(r.asDrawn.size(), static_cast<size_t>(kFrames));
    const Means steady = means(r.steady), asDrawn = means(r.asDrawn);
    std::printf("changed from the frame before %.3f -> %.3f, drawn within 1 px %.3f -> %.3f, "
                "centreline drawn within 2 px %.3f -> %.3f\n",
                asDrawn.changed, steady.changed, asDrawn.precision, steady.precision,
                asDrawn.recall, steady.recall);
    // Measured on seed 14: changed 0.094 -> 0.043, drawn within 1 px 0.909 -> 0.908, centreline
    // drawn within 2 px 0.825 -> 0.823 (over 4 still seeds of 8 frames, track_eval: 0.124 ->
    // 0.044, 0.888 -> 0.889, 0.810 -> 0.814).
    EXPECT_GT(asDrawn.changed, 0.05) << "the frames as drawn should differ (the sensor's noise)";
    EXPECT_LT(steady.changed, 0.6 * asDrawn.changed);
    EXPECT_GT(steady.precision, asDrawn.precision - 0.01);
    EXPECT_GT(steady.recall, asDrawn.recall - 0.01);
}

} // namespace
} // namespace vl::stereo_test
