// gpio.h - named output lines (the NIR LEDs, the camera trigger), requested for the daemon's
// whole life.
#pragma once

#include <string>
#include <vector>

#include "pipeline/base/expected.h"

namespace vl::hal {

struct GpioLineSpec {
    std::string role; // what the daemon calls it: "nir_leds", "trigger"
    std::string line; // name or offset on the chip
    bool activeLow = false;
};

class Gpio {
public:
    virtual ~Gpio() = default;
    [[nodiscard]] virtual std::string describe() const = 0;
    // `index` is the position of the line in the spec list the backend was opened with.
    // No allocation per call (it runs at every mode switch and trigger).
    virtual Status set(int index, bool active) = 0;
};

} // namespace vl::hal
