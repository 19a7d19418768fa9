// A config naming devices this machine does not have: each error names the key and the device
// (the build machine has no cameras, GPIO chips or DRM cards; the hil suite covers the rest).
#include <gtest/gtest.h>

#include "daemon/service/backends.h"
#include "hal/core/clock.h"
#include "hal/drm/kms_display.h"
#include "hal/gpiod/gpiod_gpio.h"
#include "tests/support/process.h"
#include "tests/support/test_support.h"

namespace vl::service {
namespace {

config::Config hardwareConfig() {
    config::Config c;
    c.camera.backend = "v4l2";
    c.camera.left = "/dev/video77";
    c.camera.sync = "free";
    c.gpio.backend = "none";
    c.display.backend = "null";
    return c;
}

std::string errorOf(const config::Config& c) {
    auto b = createBackends(c, hal::MonotonicClock::instance());
    return b ? std::string() : b.error().message;
}

TEST(MissingDevices, CameraNamesItsKeyAndDevice) {
    const std::string e = errorOf(hardwareConfig());
    EXPECT_NE(e.find("camera.left \"/dev/video77\""), std::string::npos) << e;
}

TEST(MissingDevices, VblankSyncNeedsATriggerLineWithFreeRunningBackends) {
    config::Config c = hardwareConfig();
    c.camera.sync = "vblank";
    const std::string e = errorOf(c);
    EXPECT_NE(e.find("camera.sync \"vblank\""), std::string::npos) << e;
    EXPECT_NE(e.find("gpio.trigger"), std::string::npos) << e;
}

TEST(MissingDevices, LibcameraCameraGpioChipAndDisplayCardAreNamed) {
    config::Config c = hardwareConfig();
    c.camera.backend = "libcamera";
    c.camera.left = "/base/soc/i2c@1/imx296@1a";
    const std::string cam = errorOf(c);
    EXPECT_NE(cam.find("camera.left \"/base/soc/i2c@1/imx296@1a\""), std::string::npos) << cam;

    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    auto gpio = hal::GpiodGpio::open("no-such-chip", {{"nir_leds", "NIR_LEDS", false}}, clock);
    ASSERT_FALSE(gpio);
    EXPECT_NE(gpio.error().message.find("gpio.chip \"no-such-chip\""), std::string::npos)
        << gpio.error().message;

    hal::KmsOptions k;
    auto any = hal::KmsDisplay::open(k, clock);
    ASSERT_FALSE(any);
    EXPECT_NE(any.error().message.find("display.card auto"), std::string::npos)
        << any.error().message;
    k.card = "/dev/dri/card7";
    auto named = hal::KmsDisplay::open(k, clock);
    ASSERT_FALSE(named);
    EXPECT_NE(named.error().message.find("display.card \"/dev/dri/card7\""), std::string::npos)
        << named.error().message;
    k.api = "fast";
    auto api = hal::KmsDisplay::open(k, clock);
    ASSERT_FALSE(api);
    EXPECT_NE(api.error().message.find("display.kms_api"), std::string::npos);
}

TEST(MissingDevices, ListDevicesRunsWithNothingToList) {
    const auto dir = test::scratchDir("list_devices_host");
    auto r = test::runProcess(
        {(test::binaryDir() / "daemon" / "veinlight").string(), "list-devices", "--no-libcamera"},
        dir);
    EXPECT_EQ(r.status, 0) << r.err;
    for (const char* section : {"V4L2 capture devices", "GPIO chips", "Displays"})
        EXPECT_NE(r.out.find(section), std::string::npos) << r.out;
    auto json = test::runProcess(
        {(test::binaryDir() / "daemon" / "veinlight").string(), "list-devices", "--json"}, dir);
    EXPECT_EQ(json.status, 0) << json.err;
    EXPECT_NE(json.out.find("\"v4l2\""), std::string::npos) << json.out;
}

} // namespace
} // namespace vl::service
