// sim_gpio.h - GPIO lines that exist only as a recorded timeline (gpio.backend = "sim").
//
// Every set() is stamped with the clock and kept (in a preallocated ring) for the tests that
// check the LED timing against the modes; the "nir_leds" line also switches the simulated
// LED ring in the light timeline, so the simulated cameras see it.
#pragma once

#include <array>
#include <memory>
#include <mutex>
#include <vector>

#include "hal/core/clock.h"
#include "hal/core/gpio.h"
#include "hal/sim/light_timeline.h"

namespace vl::sim {

struct GpioEvent {
    int64_t timeNs = 0;
    int line = 0;
    bool active = false;
};

class SimGpio final : public hal::Gpio {
public:
    SimGpio(std::vector<hal::GpioLineSpec> lines, hal::Clock& clock,
            std::shared_ptr<LightTimeline> light);

    [[nodiscard]] std::string describe() const override;
    Status set(int index, bool active) override;

    // The last events (oldest first), for tests and the support bundle.
    [[nodiscard]] std::vector<GpioEvent> events() const;
    [[nodiscard]] const std::vector<hal::GpioLineSpec>& lines() const { return lines_; }

private:
    static constexpr size_t kHistory = 4096;
    std::vector<hal::GpioLineSpec> lines_;
    hal::Clock& clock_;
    std::shared_ptr<LightTimeline> light_;
    int ledLine_ = -1;
    mutable std::mutex mutex_;
    std::array<GpioEvent, kHistory> events_{};
    size_t count_ = 0;
};

} // namespace vl::sim
