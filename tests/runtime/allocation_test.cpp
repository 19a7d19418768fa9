// "No heap allocation per frame once running": the whole capture -> ring -> worker -> output
// path, counted by replacing the global operator new in this test binary.
#include <atomic>
#include <cstdlib>
#include <new>
#include <thread>

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include "tests/runtime/runtime_harness.h"

// The replacements below pair malloc with free by design; GCC cannot see that.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<uint64_t> g_allocations{0};
} // namespace

void* operator new(std::size_t n) {
    if (g_counting.load(std::memory_order_relaxed))
        g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(n ? n : 1))
        return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
    return operator new(n);
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete[](void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
    std::free(p);
}

namespace vl::test {
namespace {

using namespace std::chrono_literals;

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
    g_allocations = 0;
    g_counting = true;
    std::this_thread::sleep_for(2000ms);
    g_counting = false;
    const uint64_t frames = m.processed.load() - framesBefore;
    const uint64_t shown = m.overlaysShown.load() - shownBefore;
    h.runtime->stop();

    ASSERT_GT(frames, 40u) << "the pipeline must actually run during the window";
    ASSERT_GT(shown, 40u);
    EXPECT_EQ(g_allocations.load(), 0u)
        << g_allocations.load() << " allocations over " << frames << " frames";
}

} // namespace
} // namespace vl::test
