// display.mode: auto, WxH and WxH@HZ against a connector's mode list.
#include <gtest/gtest.h>

#include "hal/drm/drm_card_list.h"

namespace vl::hal {
namespace {

DrmModeInfo mode(int w, int h, int hz, bool preferred = false) {
    DrmModeInfo m;
    m.mode.hdisplay = static_cast<uint16_t>(w);
    m.mode.vdisplay = static_cast<uint16_t>(h);
    m.mode.htotal = static_cast<uint16_t>(w + 100);
    m.mode.vtotal = static_cast<uint16_t>(h + 20);
    m.mode.clock = static_cast<uint32_t>((w + 100) * (h + 20) * hz / 1000);
    m.mode.vrefresh = static_cast<uint32_t>(hz);
    m.preferred = preferred;
    return m;
}

DrmConnectorInfo projector() {
    DrmConnectorInfo c;
    c.name = "HDMI-A-1";
    c.connected = true;
    c.modes = {mode(1920, 1080, 60), mode(1280, 720, 60, true), mode(1280, 720, 50),
               mode(1024, 768, 75)};
    return c;
}

TEST(DrmMode, AutoIsThePreferredMode) {
    auto m = pickDrmMode(projector(), "auto");
    ASSERT_TRUE(m);
    EXPECT_EQ(m->width(), 1280);
    EXPECT_NEAR(m->refreshHz(), 60.0, 0.1);
}

TEST(DrmMode, SizeAndRate) {
    auto first = pickDrmMode(projector(), "1280x720");
    ASSERT_TRUE(first);
    EXPECT_NEAR(first->refreshHz(), 60.0, 0.1) << "the first of that size";
    auto fifty = pickDrmMode(projector(), "1280x720@50");
    ASSERT_TRUE(fifty) << fifty.error().message;
    EXPECT_NEAR(fifty->refreshHz(), 50.0, 0.1);
    EXPECT_EQ(fifty->text(), "1280x720@50.00");
}

TEST(DrmMode, UnknownOrMalformedModesNameWhatThereIs) {
    auto missing = pickDrmMode(projector(), "800x600");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("display.mode \"800x600\""), std::string::npos);
    EXPECT_NE(missing.error().message.find("1024x768@75.00"), std::string::npos)
        << missing.error().message;
    for (const char* bad : {"big", "1280x", "1280x720@", "1280x720@fast", "1280x720x3"}) {
        auto m = pickDrmMode(projector(), bad);
        ASSERT_FALSE(m) << bad;
        EXPECT_NE(m.error().message.find("WIDTHxHEIGHT"), std::string::npos) << bad;
    }
    DrmConnectorInfo off = projector();
    off.modes.clear();
    EXPECT_FALSE(pickDrmMode(off, "auto"));
}

} // namespace
} // namespace vl::hal
