// gpio_chip_list.h - the GPIO chips of this machine and their lines, as libgpiod sees them
// (for `veinlight list-devices` and for errors that say what there is).
#pragma once

#include <string>
#include <vector>

namespace vl::hal {

struct GpioLineInfo {
    unsigned offset = 0;
    std::string name;     // "" when the line has none
    std::string consumer; // who holds it, "" when free
    bool output = false;
    bool activeLow = false;
};

struct GpioChipInfo {
    std::string name;  // gpiochip0
    std::string label; // the driver's label
    std::string path;  // /dev/gpiochip0
    std::vector<GpioLineInfo> lines;
};

std::vector<GpioChipInfo> listGpioChips();
// "gpiochip0 [veinlight-hil] (8 lines), ..." or "no GPIO chip here".
std::string gpioChipSummary(const std::vector<GpioChipInfo>& chips);

} // namespace vl::hal
