// vblank_pacer.h - a simulated vertical blank for displays without one (png, null): returns
// at the next multiple of the refresh period since the start, like a real vblank would.
#pragma once

#include <cstdint>

#include "hal/core/clock.h"
#include "hal/core/display.h"

namespace vl::hal {

class VblankPacer {
public:
    VblankPacer(Clock& clock, double refreshHz)
        : clock_(clock)
        , periodNs_(static_cast<int64_t>(1e9 / refreshHz))
        , originNs_(clock.nowNs()) {}

    // Sleeps to the next vblank after now and returns it.
    FlipInfo waitForVblank() {
        const int64_t now = clock_.nowNs();
        int64_t next = originNs_ + ((now - originNs_) / periodNs_ + 1) * periodNs_;
        // A caller that fell behind still gets one refresh per call, never a burst.
        if (next <= lastNs_)
            next = lastNs_ + periodNs_;
        clock_.sleepUntil(next);
        lastNs_ = next;
        return {static_cast<uint64_t>((next - originNs_) / periodNs_), next};
    }
    [[nodiscard]] int64_t periodNs() const { return periodNs_; }

private:
    Clock& clock_;
    int64_t periodNs_;
    int64_t originNs_;
    int64_t lastNs_ = 0;
};

} // namespace vl::hal
