// The gpiod GPIO backend on gpio-sim: lines by name and by offset, active-low, the levels read
// back through gpio-sim's sysfs, the timing kept for the metrics, and errors that name the key.
#include <gtest/gtest.h>

#include "hal/core/clock.h"
#include "hal/gpiod/gpio_chip_list.h"
#include "hal/gpiod/gpiod_gpio.h"
#include "tests/hil/hil_env.h"

namespace vl::test::hil {
namespace {

std::vector<hal::GpioLineSpec> rigLines() {
    return {{"nir_leds", "NIR_LEDS", false}, {"trigger", "3", false}, {"spare", "5", true}};
}

TEST(GpiodHil, DrivesLinesByNameAndOffsetAndTheyReadBackInSysfs) {
    VL_REQUIRE_HIL();
    auto g = hal::GpiodGpio::open("veinlight-hil", rigLines(), hal::MonotonicClock::instance());
    ASSERT_TRUE(g) << g.error().message;
    EXPECT_EQ((*g)->offset(0), 0u);
    EXPECT_EQ((*g)->offset(1), 3u);
    // Requested inactive: low, and high for the active-low line.
    EXPECT_EQ(gpioSimValue(0), 0);
    EXPECT_EQ(gpioSimValue(3), 0);
    EXPECT_EQ(gpioSimValue(5), 1);

    ASSERT_TRUE((*g)->set(0, true));
    EXPECT_EQ(gpioSimValue(0), 1);
    ASSERT_TRUE((*g)->set(2, true));
    EXPECT_EQ(gpioSimValue(5), 0) << "active low: active drives the line low";
    ASSERT_TRUE((*g)->set(1, true));
    ASSERT_TRUE((*g)->set(1, false));
    EXPECT_EQ(gpioSimValue(3), 0);
    ASSERT_TRUE((*g)->set(0, false));
    EXPECT_EQ(gpioSimValue(0), 0);

    const int64_t now = hal::MonotonicClock::instance().nowNs();
    const hal::GpioLineTiming t = (*g)->timing(0);
    EXPECT_EQ(t.switches, 2u);
    EXPECT_FALSE(t.active);
    EXPECT_GT(t.lastChangeNs, now - hal::kNsPerS);
    EXPECT_LE(t.lastChangeNs, now);
    EXPECT_GT(t.maxSetNs, 0);
    const auto events = (*g)->events();
    ASSERT_EQ(events.size(), 5u);
    EXPECT_EQ(events.front().line, 0);
    EXPECT_TRUE(events.front().active);
    for (size_t i = 1; i < events.size(); ++i)
        EXPECT_GE(events[i].timeNs, events[i - 1].timeNs);

    // A burst like a trigger every refresh: each set is one ioctl; the slowest is reported.
    for (int i = 0; i < 500; ++i)
        ASSERT_TRUE((*g)->set(1, i % 2 == 0));
    std::printf("gpio-sim set(): slowest %.1f us over 500 toggles\n",
                static_cast<double>((*g)->timing(1).maxSetNs) * 1e-3);
}

TEST(GpiodHil, LetsGoOfTheLinesWhenClosed) {
    VL_REQUIRE_HIL();
    {
        auto g = hal::GpiodGpio::open("veinlight-hil", rigLines(), hal::MonotonicClock::instance());
        ASSERT_TRUE(g) << g.error().message;
        bool heldByUs = false;
        for (const hal::GpioChipInfo& c : hal::listGpioChips())
            if (c.label == "veinlight-hil")
                heldByUs = c.lines[0].consumer == "veinlightd" && c.lines[0].output;
        EXPECT_TRUE(heldByUs);
    }
    for (const hal::GpioChipInfo& c : hal::listGpioChips()) {
        if (c.label == "veinlight-hil") {
            EXPECT_TRUE(c.lines[0].consumer.empty());
        }
    }
}

TEST(GpiodHil, FindsTheChipByLabelNameAndPath) {
    VL_REQUIRE_HIL();
    const std::string name = gpioSimChipName();
    ASSERT_FALSE(name.empty());
    for (const std::string& chip : {std::string("veinlight-hil"), name, "/dev/" + name}) {
        auto g = hal::GpiodGpio::open(chip, rigLines(), hal::MonotonicClock::instance());
        EXPECT_TRUE(g) << chip << ": " << g.error().message;
    }
}

TEST(GpiodHil, NamesTheKeyOfAMissingChipOrLineAndTheHolderOfABusyLine) {
    VL_REQUIRE_HIL();
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    auto chip = hal::GpiodGpio::open("no-such-chip", rigLines(), clock);
    ASSERT_FALSE(chip);
    EXPECT_NE(chip.error().message.find("gpio.chip \"no-such-chip\""), std::string::npos)
        << chip.error().message;
    EXPECT_NE(chip.error().message.find("veinlight-hil"), std::string::npos)
        << "lists the chips: " << chip.error().message;

    auto line = hal::GpiodGpio::open("veinlight-hil", {{"nir_leds", "LED_RING", false}}, clock);
    ASSERT_FALSE(line);
    EXPECT_NE(line.error().message.find("gpio.nir_leds \"LED_RING\""), std::string::npos)
        << line.error().message;
    EXPECT_NE(line.error().message.find("NIR_LEDS (0)"), std::string::npos)
        << "lists the named lines: " << line.error().message;

    auto offset = hal::GpiodGpio::open("veinlight-hil", {{"trigger", "42", false}}, clock);
    ASSERT_FALSE(offset);
    EXPECT_NE(offset.error().message.find("has 8 lines"), std::string::npos)
        << offset.error().message;

    auto first = hal::GpiodGpio::open("veinlight-hil", rigLines(), clock);
    ASSERT_TRUE(first) << first.error().message;
    auto second = hal::GpiodGpio::open("veinlight-hil", rigLines(), clock);
    ASSERT_FALSE(second);
    EXPECT_NE(second.error().message.find("in use by \"veinlightd\""), std::string::npos)
        << second.error().message;
}

} // namespace
} // namespace vl::test::hil
