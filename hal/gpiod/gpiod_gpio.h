// gpiod_gpio.h - the LED and trigger lines on a real GPIO chip through libgpiod 1.6's C API
// (gpio.backend = "gpiod").
//
// The chip is named by label, name (gpiochip0) or path, each line by name or offset; lines are
// requested as outputs, inactive, for the daemon's whole life, with active-low handled by the
// kernel. set() is one ioctl on a line handle (the C++ binding's set_value builds a vector per
// call; the C call does not allocate), timed and stamped for the metrics. If the chip goes
// away, set() fails naming the line, and later calls reopen the chip and request the lines
// again (at most once a second).
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hal/core/clock.h"
#include "hal/core/gpio.h"

struct gpiod_chip;
struct gpiod_line;

namespace vl::hal {

struct GpioEventRecord {
    int64_t timeNs = 0; // when the kernel had taken the new level
    int line = 0;
    bool active = false;
    int32_t setNs = 0; // how long the call took
};

class GpiodGpio final : public Gpio {
public:
    // Opens `chip` and requests `lines`; errors name the key (gpio.chip, gpio.nir_leds, ...)
    // and list the chips or the named lines there are.
    static Expected<std::unique_ptr<GpiodGpio>> open(const std::string& chip,
                                                     std::vector<GpioLineSpec> lines, Clock& clock);
    ~GpiodGpio() override;

    [[nodiscard]] std::string describe() const override;
    Status set(int index, bool active) override;
    [[nodiscard]] GpioLineTiming timing(int index) const override;

    // The last changes (oldest first), for tests and support bundles.
    [[nodiscard]] std::vector<GpioEventRecord> events() const;
    [[nodiscard]] unsigned offset(int index) const;

    GpiodGpio(std::string chip, std::vector<GpioLineSpec> lines, Clock& clock);

private:
    static constexpr size_t kMaxLines = 8;
    static constexpr size_t kHistory = 1024;
    struct ChipCloser {
        void operator()(gpiod_chip* c) const;
    };
    struct LineState {
        gpiod_line* line = nullptr; // owned by the chip
        unsigned offset = 0;
        std::atomic<uint64_t> switches{0};
        std::atomic<bool> active{false};
        std::atomic<int64_t> lastChangeNs{0};
        std::atomic<int64_t> maxSetNs{0};
    };

    Status request();
    void release();

    std::string chipSpec_;
    std::vector<GpioLineSpec> specs_;
    Clock& clock_;
    std::unique_ptr<gpiod_chip, ChipCloser> chip_;
    std::string chipName_, chipLabel_;
    std::array<LineState, kMaxLines> lines_;
    bool lost_ = false;
    int64_t nextReopenNs_ = 0;

    mutable std::mutex historyMutex_;
    std::array<GpioEventRecord, kHistory> history_{};
    size_t historyCount_ = 0;
};

} // namespace vl::hal
