// The four threads together on fake devices: triggers only in dark refreshes, overlays shown,
// a scan in an idle window with the LEDs off, a stalled camera restarted and the projector
// blanked meanwhile.
#include <thread>

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include "hal/core/trigger_tag.h"
#include "tests/runtime/runtime_harness.h"

namespace vl::test {
namespace {

using namespace std::chrono_literals;

class ThreadsTest : public ::testing::Test {
protected:
    void SetUp() override { spdlog::set_level(spdlog::level::warn); }
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
};

TEST_F(ThreadsTest, NirExposuresFallInDarkRefreshesAndOverlaysAreShown) {
    config::Config c = harnessConfig();
    Harness h = makeHarness(c, clock);
    h.runtime->start();
    std::this_thread::sleep_for(1500ms);
    h.runtime->stop();

    const auto& m = h.runtime->metrics();
    EXPECT_GT(m.overlaysShown.load(), 10u);
    EXPECT_GT(m.processed.load(), 10u);
    const auto flips = h.display->flips();
    const auto triggers = h.left->triggers();
    ASSERT_GT(triggers.size(), 10u);
    size_t checked = 0;
    for (const auto& [tag, t] : triggers) {
        ASSERT_EQ(hal::TriggerTag::decode(tag).kind, hal::TriggerTag::Kind::Nir);
        // The refresh the exposure starts in is dark, and the next flip comes after the
        // exposure has ended.
        auto it = std::find_if(flips.begin(), flips.end(),
                               [t = t](const Flip& f) { return f.vblankNs == t; });
        ASSERT_NE(it, flips.end()) << "every trigger is at a vblank";
        EXPECT_TRUE(it->dark);
        if (it + 1 != flips.end()) {
            EXPECT_GE((it + 1)->vblankNs - t, int64_t{c.camera.nirExposureUs} * 1000);
            ++checked;
        }
    }
    EXPECT_GT(checked, 10u);
    // The latency histogram saw every shown overlay.
    EXPECT_EQ(service::LatencyHistogram::count(m.latencyUs.snapshot(), {}), m.overlaysShown.load());
}

TEST_F(ThreadsTest, StillHandIsScannedWithLedsOffAndEveryPatternTagged) {
    config::Config c = harnessConfig();
    c.schedule.scanOnStart = true;
    Harness h = makeHarness(c, clock);
    h.runtime->start();
    for (int i = 0; i < 200 && h.runtime->metrics().scansAcquired.load() == 0; ++i)
        std::this_thread::sleep_for(50ms);
    std::this_thread::sleep_for(300ms); // back in NIR
    h.runtime->stop();

    const auto& m = h.runtime->metrics();
    ASSERT_EQ(m.scansAcquired.load(), 1u);
    const service::ScanPlan plan(h.runtime->backends().scanLayout);
    EXPECT_EQ(m.patternsShown.load(), plan.steps().size());

    // The pattern triggers come in plan order, between an LED-off and an LED-on event.
    const auto events = h.gpio->events();
    int64_t ledOff = -1, ledOnAfter = -1;
    for (const auto& e : events) {
        if (!e.active && ledOff < 0)
            ledOff = e.timeNs;
        else if (e.active && ledOff >= 0 && ledOnAfter < 0)
            ledOnAfter = e.timeNs;
    }
    ASSERT_GT(ledOff, 0);
    ASSERT_GT(ledOnAfter, ledOff);
    size_t step = 0;
    for (const auto& [code, t] : h.left->triggers()) {
        const hal::TriggerTag tag = hal::TriggerTag::decode(code);
        if (tag.kind == hal::TriggerTag::Kind::Nir) {
            EXPECT_TRUE(t < ledOff || t >= ledOnAfter) << "no NIR exposure while scanning";
            continue;
        }
        ASSERT_LT(step, plan.steps().size());
        EXPECT_EQ(tag.kind, plan.steps()[step].kind);
        EXPECT_EQ(tag.pattern, plan.steps()[step].pattern);
        EXPECT_GE(t, ledOff + int64_t{c.gpio.ledSettleUs} * 1000) << "LEDs settled off";
        EXPECT_LT(t, ledOnAfter);
        ++step;
    }
    EXPECT_EQ(step, plan.steps().size());
}

TEST_F(ThreadsTest, StalledCameraIsRestartedAndTheProjectorBlanksMeanwhile) {
    config::Config c = harnessConfig();
    Harness h = makeHarness(c, clock);
    h.runtime->start();
    std::this_thread::sleep_for(600ms);
    auto& m = h.runtime->metrics();
    ASSERT_GT(m.overlaysShown.load(), 5u);

    h.left->stalled = true;
    std::this_thread::sleep_for(800ms);
    EXPECT_GE(m.camera[0].restarts.load(), 1u);
    EXPECT_GE(h.left->starts.load(), 2);
    EXPECT_EQ(m.mode.load(), service::Mode::Blank);
    const uint64_t shownWhileStalled = m.overlaysShown.load();
    std::this_thread::sleep_for(300ms);
    EXPECT_EQ(m.overlaysShown.load(), shownWhileStalled) << "no overlay from a dead camera";

    h.left->stalled = false;
    std::this_thread::sleep_for(1500ms);
    EXPECT_EQ(m.mode.load(), service::Mode::Nir);
    EXPECT_GT(m.overlaysShown.load(), shownWhileStalled) << "recovered";
    h.runtime->stop();
}

} // namespace
} // namespace vl::test
