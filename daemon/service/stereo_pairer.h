// stereo_pairer.h - pairs the left and right camera rings by timestamp, newest pair first.
//
// The worker must never fall behind the cameras: when several pairs are waiting it takes the
// newest and drops the older ones (counted), and frames that can no longer find a partner
// within the tolerance are released (counted as unpaired). Nothing here allocates.
#pragma once

#include <cstdint>

#include "daemon/service/spsc_ring.h"
#include "hal/core/frame.h"

namespace vl::service {

struct PairingCounters {
    uint64_t pairs = 0;         // pairs handed to the worker
    uint64_t dropped = 0;       // frames that had a partner but a newer pair won
    uint64_t unpairedLeft = 0;  // left frames released without a partner
    uint64_t unpairedRight = 0; // right frames released without a partner
};

class StereoPairer {
public:
    using Ring = SpscRing<hal::FrameSlot>;

    explicit StereoPairer(int64_t toleranceNs)
        : toleranceNs_(toleranceNs) {}
    void setTolerance(int64_t toleranceNs) { toleranceNs_ = toleranceNs; }

    // Looks at both rings. On true, left.peek(0) and right.peek(0) are the newest pair; the
    // caller processes them in place and then calls finish(). On false there is no pair yet;
    // frames that can never pair have been released.
    bool next(Ring& left, Ring& right);
    void finish(Ring& left, Ring& right);

    [[nodiscard]] const PairingCounters& counters() const { return counters_; }

private:
    [[nodiscard]] bool matches(int64_t a, int64_t b) const {
        return (a > b ? a - b : b - a) <= toleranceNs_;
    }
    int64_t toleranceNs_;
    PairingCounters counters_;
};

} // namespace vl::service
