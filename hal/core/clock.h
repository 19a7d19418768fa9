// clock.h - time as the runtime sees it: CLOCK_MONOTONIC nanoseconds, behind an interface so
// that the scheduler and the pacing loops can be driven by a fake clock in tests.
#pragma once

#include <cstdint>

namespace vl::hal {

class Clock {
public:
    virtual ~Clock() = default;
    [[nodiscard]] virtual int64_t nowNs() const = 0;
    // Returns at (or soon after) `deadlineNs`, or at once if it has passed.
    virtual void sleepUntil(int64_t deadlineNs) = 0;
};

// The real clock: CLOCK_MONOTONIC, clock_nanosleep(TIMER_ABSTIME).
class MonotonicClock final : public Clock {
public:
    [[nodiscard]] int64_t nowNs() const override;
    void sleepUntil(int64_t deadlineNs) override;
    static MonotonicClock& instance();
};

inline constexpr int64_t kNsPerMs = 1'000'000;
inline constexpr int64_t kNsPerUs = 1'000;
inline constexpr int64_t kNsPerS = 1'000'000'000;

} // namespace vl::hal
