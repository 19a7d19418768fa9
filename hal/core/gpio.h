// gpio.h - named output lines (the NIR LEDs, the camera trigger), requested for the daemon's
// whole life.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/base/expected.h"

namespace vl::hal {

struct GpioLineSpec {
    std::string role; // what the daemon calls it: "nir_leds", "trigger"
    std::string line; // name or offset on the chip
    bool activeLow = false;
};

// How a line has been switched, for the metrics: backends that drive real lines stamp each
// change when the kernel has taken it, and time the call.
struct GpioLineTiming {
    uint64_t switches = 0;    // changes of level since open
    bool active = false;      // the level set last
    int64_t lastChangeNs = 0; // CLOCK_MONOTONIC when the last change took effect
    int64_t maxSetNs = 0;     // the slowest set() so far
};

class Gpio {
public:
    virtual ~Gpio() = default;
    [[nodiscard]] virtual std::string describe() const = 0;
    // `index` is the position of the line in the spec list the backend was opened with.
    // No allocation per call (it runs at every mode switch and trigger).
    virtual Status set(int index, bool active) = 0;
    // The timing of line `index`; backends without real lines report nothing.
    [[nodiscard]] virtual GpioLineTiming timing(int index) const {
        (void)index;
        return {};
    }
};

} // namespace vl::hal
