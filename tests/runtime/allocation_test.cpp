// "No heap allocation per frame once running": the whole capture -> ring -> worker -> output
// path, every operator new counted (tests/support/allocation_counter.h).
#include <array>
#include <cstdint>
#include <memory>
#include <new>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "pipeline/render/steady_overlay.h"
#include "tests/runtime/runtime_harness.h"
#include "tests/support/allocation_counter.h"

namespace vl::test {
namespace {

using namespace std::chrono_literals;

// The counter behind the zero above sees every form of operator new.
TEST(Allocation, TheCounterCountsEveryFormOfNew) {
    struct alignas(64) Aligned {
        char bytes[64];
    };
    const uint64_t before = allocationCount();
    auto one = std::make_unique<int>(1);
    auto many = std::make_unique<int[]>(8);
    auto aligned = std::make_unique<Aligned>();
    std::unique_ptr<int> maybe(new (std::nothrow) int(2));
    ASSERT_TRUE(one && many && aligned && maybe);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(aligned.get()) % 64, 0u);
    EXPECT_EQ(allocationCount() - before, 4u);
}

TEST(Allocation, NoHeapAllocationPerFrameInSteadyState) {
    spdlog::set_level(spdlog::level::off);
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    config::Config c = harnessConfig(); // no scans: a scan is not a per-frame event
    Harness h = makeHarness(c, clock);
    h.runtime->start();
    std::this_thread::sleep_for(700ms); // warm-up: threads started, first frames through

    const auto& m = h.runtime->metrics();
    const uint64_t framesBefore = m.processed.load();
    const uint64_t shownBefore = m.overlaysShown.load();
    const uint64_t allocationsBefore = allocationCount();
    std::this_thread::sleep_for(2000ms);
    const uint64_t allocations = allocationCount() - allocationsBefore;
    const uint64_t frames = m.processed.load() - framesBefore;
    const uint64_t shown = m.overlaysShown.load() - shownBefore;
    h.runtime->stop();

    ASSERT_GT(frames, 40u) << "the pipeline must actually run during the window";
    ASSERT_GT(shown, 40u);
    EXPECT_EQ(allocations, 0u) << allocations << " allocations over " << frames << " frames";
}

// The 3D overlay's vote over a resting hand's frames (render/steady_overlay.h) keeps its
// history in what its first frame allocated.
TEST(Allocation, TheSteadyOverlayAllocatesOnlyOnItsFirstFrame) {
    render::SteadyOverlay steady(3);
    std::array<cv::Mat, 2> drawn; // two frames of a flickering vein (cv::line allocates)
    for (int k = 0; k < 2; ++k) {
        drawn[k] = cv::Mat(720, 1280, CV_8UC3, cv::Scalar::all(0));
        cv::line(drawn[k], {100 + 3 * k, 100}, {900, 600}, cv::Scalar(255, 128, 0), 5);
    }
    cv::Mat frame = drawn[0].clone();
    steady.apply(frame);
    const uint64_t before = allocationCount();
    for (int i = 0; i < 20; ++i) {
        drawn[i % 2].copyTo(frame);
        steady.apply(frame);
        if (i == 9)
            steady.reset(); // a moved hand: the vote starts again in the same buffers
    }
    EXPECT_EQ(allocationCount() - before, 0u);
    EXPECT_EQ(steady.held(), 3);
}

} // namespace
} // namespace vl::test
