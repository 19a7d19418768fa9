// sim_gpio.cpp
#include "hal/sim/sim_gpio.h"

namespace vl::sim {

SimGpio::SimGpio(std::vector<hal::GpioLineSpec> lines, hal::Clock& clock,
                 std::shared_ptr<LightTimeline> light)
    : lines_(std::move(lines))
    , clock_(clock)
    , light_(std::move(light)) {
    for (size_t i = 0; i < lines_.size(); ++i)
        if (lines_[i].role == "nir_leds")
            ledLine_ = static_cast<int>(i);
}

std::string SimGpio::describe() const {
    return "sim gpio (" + std::to_string(lines_.size()) + " lines)";
}

Status SimGpio::set(int index, bool active) {
    if (index < 0 || index >= static_cast<int>(lines_.size()))
        return Error::failed("sim gpio: no line " + std::to_string(index));
    const int64_t now = clock_.nowNs();
    {
        std::lock_guard lock(mutex_);
        events_[count_ % kHistory] = {now, index, active};
        ++count_;
    }
    if (index == ledLine_ && light_)
        light_->ledsChanged(now, active);
    return {};
}

std::vector<GpioEvent> SimGpio::events() const {
    std::lock_guard lock(mutex_);
    std::vector<GpioEvent> out;
    const size_t first = count_ > kHistory ? count_ - kHistory : 0;
    for (size_t i = first; i < count_; ++i)
        out.push_back(events_[i % kHistory]);
    return out;
}

} // namespace vl::sim
