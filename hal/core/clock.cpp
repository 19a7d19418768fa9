// clock.cpp
#include "hal/core/clock.h"

#include <cerrno>
#include <time.h>

namespace vl::hal {

int64_t MonotonicClock::nowNs() const {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void MonotonicClock::sleepUntil(int64_t deadlineNs) {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(deadlineNs / kNsPerS);
    ts.tv_nsec = static_cast<long>(deadlineNs % kNsPerS);
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
}

MonotonicClock& MonotonicClock::instance() {
    static MonotonicClock clock;
    return clock;
}

} // namespace vl::hal
