// The KMS display on vkms: modeset (atomic and legacy), flips paced by the vblank with their
// sequence and time, what was shown checked through vkms's CRC in debugfs, the projector
// unplugged and plugged again (sysfs connector status), and errors that name the key.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "hal/core/clock.h"
#include "hal/drm/kms_display.h"
#include "tests/hil/hil_env.h"

namespace vl::test::hil {
namespace {

using namespace std::chrono_literals;

hal::KmsOptions options(const std::string& api) {
    hal::KmsOptions o;
    o.api = api;
    return o;
}

// Shows `frame` (or black) for `refreshes` refreshes and returns the CRC vkms computed last.
std::optional<uint32_t> crcOf(hal::KmsDisplay& d, CrcReader& crc, const cv::Mat* frame,
                              int refreshes = 5) {
    uint64_t seq = 0;
    for (int i = 0; i < refreshes; ++i) {
        auto f = frame ? d.show(*frame) : d.blank();
        if (!f) {
            ADD_FAILURE() << f.error().message;
            return std::nullopt;
        }
        seq = f->sequence;
        (void)crc.newest(); // keep the kernel's CRC ring drained
    }
    // The CRC of the frames after the first flip of the series are all the same image.
    std::optional<std::pair<uint64_t, uint32_t>> last;
    waitFor(
        [&] {
            last = crc.newest();
            return last && last->first >= seq;
        },
        2s);
    if (!last)
        return std::nullopt;
    if (last->first < seq)
        ADD_FAILURE() << "no CRC for vblank " << seq << " (newest: frame " << last->first << ")";
    return last->second;
}

class KmsHil : public testing::TestWithParam<const char*> {};

TEST_P(KmsHil, ModesetsAndFlipsOncePerRefresh) {
    VL_REQUIRE_HIL();
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    auto d = hal::KmsDisplay::open(options(GetParam()), clock);
    ASSERT_TRUE(d) << d.error().message;
    EXPECT_EQ((*d)->atomic(), std::string(GetParam()) != "legacy");
    EXPECT_EQ((*d)->connectorName(), "Virtual-1");
    EXPECT_EQ((*d)->size(), cv::Size(1024, 768)) << "the preferred mode";
    EXPECT_NEAR((*d)->refreshHz(), 60.0, 0.5);
    std::printf("%s\n", (*d)->describe().c_str());

    cv::Mat frame((*d)->size(), CV_8UC3, cv::Scalar(0, 128, 255));
    const double period = 1e9 / (*d)->refreshHz();
    hal::FlipInfo prev;
    for (int i = 0; i < 30; ++i) {
        auto f = i % 2 ? (*d)->show(frame) : (*d)->blank();
        ASSERT_TRUE(f) << f.error().message;
        const int64_t now = clock.nowNs();
        EXPECT_LE(f->vblankNs, now);
        // Returns at the vblank (the emulated machine may be slow to run us afterwards).
        EXPECT_GT(f->vblankNs, now - 500 * hal::kNsPerMs);
        if (i > 0) {
            ASSERT_GT(f->sequence, prev.sequence);
            // The vblank time agrees with the vblank counter.
            const double byTime = static_cast<double>(f->vblankNs - prev.vblankNs) / period;
            EXPECT_NEAR(byTime, static_cast<double>(f->sequence - prev.sequence), 0.5);
        }
        prev = *f;
    }
}

TEST_P(KmsHil, ShowsWhatItIsGivenAsTheCrcConfirms) {
    VL_REQUIRE_HIL();
    CrcReader crc;
    ASSERT_TRUE(crc.ok()) << "no vkms CRC in debugfs";
    auto d = hal::KmsDisplay::open(options(GetParam()), hal::MonotonicClock::instance());
    ASSERT_TRUE(d) << d.error().message;
    cv::Mat a((*d)->size(), CV_8UC3, cv::Scalar(0, 0, 0));
    cv::circle(a, {300, 300}, 120, cv::Scalar(40, 200, 90), -1);
    cv::Mat b = a.clone();
    cv::rectangle(b, {600, 100, 200, 400}, cv::Scalar(255, 255, 255), -1);

    const auto crcA = crcOf(**d, crc, &a);
    const auto crcB = crcOf(**d, crc, &b);
    const auto crcA2 = crcOf(**d, crc, &a);
    const auto crcBlack = crcOf(**d, crc, nullptr);
    ASSERT_TRUE(crcA && crcB && crcA2 && crcBlack);
    EXPECT_EQ(*crcA, *crcA2) << "the same image gives the same CRC";
    EXPECT_NE(*crcA, *crcB) << "a different image reached the CRTC";
    EXPECT_NE(*crcA, *crcBlack) << "blank() puts black on screen";
}

TEST_P(KmsHil, ComesBackAfterTheProjectorIsUnpluggedAndPluggedIn) {
    VL_REQUIRE_HIL();
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    auto d = hal::KmsDisplay::open(options(GetParam()), clock);
    ASSERT_TRUE(d) << d.error().message;
    cv::Mat frame((*d)->size(), CV_8UC3, cv::Scalar(200, 50, 50));
    ASSERT_TRUE((*d)->show(frame));

    ASSERT_TRUE(setConnectorStatus("Virtual-1", "off"));
    // Seen within a few refreshes, then every call fails, paced at the refresh period.
    bool failed = false;
    for (int i = 0; i < 20 && !failed; ++i)
        failed = !(*d)->show(frame);
    ASSERT_TRUE(failed) << "show() went on with the projector unplugged";
    EXPECT_FALSE((*d)->present());
    const int64_t t0 = clock.nowNs();
    for (int i = 0; i < 10; ++i) {
        auto f = (*d)->blank();
        ASSERT_FALSE(f);
        EXPECT_NE(f.error().message.find("Virtual-1"), std::string::npos) << f.error().message;
    }
    const double periods = static_cast<double>(clock.nowNs() - t0) * (*d)->refreshHz() * 1e-9;
    EXPECT_GE(periods, 9.0) << "errors are paced like refreshes";

    ASSERT_TRUE(setConnectorStatus("Virtual-1", "detect"));
    ASSERT_TRUE(waitFor([&] { return static_cast<bool>((*d)->show(frame)); }, 5s))
        << "the display did not come back by itself";
    EXPECT_TRUE((*d)->present());
    CrcReader crc;
    const auto shown = crcOf(**d, crc, &frame);
    const auto black = crcOf(**d, crc, nullptr);
    ASSERT_TRUE(shown && black);
    EXPECT_NE(*shown, *black) << "frames reach the screen again";
}

INSTANTIATE_TEST_SUITE_P(Api, KmsHil, testing::Values("atomic", "legacy"));

TEST(KmsHilErrors, NameTheKeyAndWhatThereIs) {
    VL_REQUIRE_HIL();
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    hal::KmsOptions o;
    o.connector = "HDMI-A-7";
    auto conn = hal::KmsDisplay::open(o, clock);
    ASSERT_FALSE(conn);
    EXPECT_NE(conn.error().message.find("HDMI-A-7"), std::string::npos) << conn.error().message;
    EXPECT_NE(conn.error().message.find("Virtual-1"), std::string::npos) << conn.error().message;

    o = {};
    o.mode = "1234x567";
    auto mode = hal::KmsDisplay::open(o, clock);
    ASSERT_FALSE(mode);
    EXPECT_NE(mode.error().message.find("display.mode \"1234x567\""), std::string::npos)
        << mode.error().message;
    EXPECT_NE(mode.error().message.find("1024x768@60.00"), std::string::npos)
        << mode.error().message;

    o = {};
    o.card = "/dev/dri/card9";
    auto card = hal::KmsDisplay::open(o, clock);
    ASSERT_FALSE(card);
    EXPECT_NE(card.error().message.find("display.card \"/dev/dri/card9\""), std::string::npos)
        << card.error().message;

    o = {};
    o.mode = "1280x1024";
    auto other = hal::KmsDisplay::open(o, clock);
    ASSERT_TRUE(other) << other.error().message;
    EXPECT_EQ((*other)->size(), cv::Size(1280, 1024));
    auto second = hal::KmsDisplay::open({}, clock);
    ASSERT_FALSE(second) << "two masters of one card";
    EXPECT_NE(second.error().message.find("DRM master"), std::string::npos)
        << second.error().message;
}

} // namespace
} // namespace vl::test::hil
