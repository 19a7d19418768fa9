// gpio_chip_list.cpp
#include "hal/gpiod/gpio_chip_list.h"

#include <gpiod.h>

namespace vl::hal {

std::vector<GpioChipInfo> listGpioChips() {
    std::vector<GpioChipInfo> out;
    gpiod_chip_iter* iter = gpiod_chip_iter_new();
    if (!iter)
        return out;
    gpiod_chip* chip;
    gpiod_foreach_chip(iter, chip) {
        GpioChipInfo c;
        c.name = gpiod_chip_name(chip);
        c.label = gpiod_chip_label(chip);
        c.path = "/dev/" + c.name;
        const unsigned n = gpiod_chip_num_lines(chip);
        for (unsigned i = 0; i < n; ++i) {
            gpiod_line* line = gpiod_chip_get_line(chip, i);
            if (!line)
                continue;
            GpioLineInfo l;
            l.offset = i;
            if (const char* name = gpiod_line_name(line))
                l.name = name;
            if (const char* consumer = gpiod_line_consumer(line))
                l.consumer = consumer;
            l.output = gpiod_line_direction(line) == GPIOD_LINE_DIRECTION_OUTPUT;
            l.activeLow = gpiod_line_active_state(line) == GPIOD_LINE_ACTIVE_STATE_LOW;
            c.lines.push_back(std::move(l));
        }
        out.push_back(std::move(c));
    }
    gpiod_chip_iter_free(iter); // closes the last chip too
    return out;
}

std::string gpioChipSummary(const std::vector<GpioChipInfo>& chips) {
    if (chips.empty())
        return "no GPIO chip here";
    std::string s;
    for (const GpioChipInfo& c : chips)
        s += (s.empty() ? "" : ", ") + c.name + " [" + c.label + "] (" +
             std::to_string(c.lines.size()) + " lines)";
    return s;
}

} // namespace vl::hal
