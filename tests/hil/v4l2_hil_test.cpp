// The V4L2 camera on vivid (two instances: vivid-000 single-planar, vivid-001 multi-planar)
// and on vimc's raw capture node: format choice, size, increasing sequence and timestamps,
// interrupt, bad names, and a device unbound and rebound while streaming.
#include <algorithm>
#include <thread>

#include <gtest/gtest.h>

#include "hal/core/clock.h"
#include "hal/v4l2/v4l2_camera.h"
#include "tests/hil/camera_checks.h"
#include "tests/hil/hil_env.h"

namespace vl::test::hil {
namespace {

using namespace std::chrono_literals;
using hal::CaptureStatus;

hal::V4l2CameraOptions options(const std::string& device, cv::Size size = {640, 480}) {
    hal::V4l2CameraOptions o;
    o.key = "camera.left";
    o.device = device;
    o.size = size;
    return o;
}

TEST(V4l2Hil, CapturesGrayFromASinglePlanarNode) {
    VL_REQUIRE_HIL();
    auto cam = hal::V4l2Camera::open(options("vivid-000-vid-cap"), hal::MonotonicClock::instance());
    ASSERT_TRUE(cam) << cam.error().message;
    EXPECT_FALSE((*cam)->multiplanar());
    EXPECT_EQ((*cam)->formatName(), "GREY") << "a mono format is preferred";
    {
        auto started = (*cam)->start({8000, 1.0, 30.0});
        ASSERT_TRUE(started) << started.error().message;
    }
    expectFrames(**cam, 12);
    (*cam)->stop();
}

TEST(V4l2Hil, CapturesFromAMultiPlanarNodeInForcedFormats) {
    VL_REQUIRE_HIL();
    for (const char* format : {"Y16", "YUYV", "NV12"}) {
        SCOPED_TRACE(format);
        auto o = options("platform:vivid-001", {1280, 720});
        o.pixelFormat = format;
        auto cam = hal::V4l2Camera::open(o, hal::MonotonicClock::instance());
        ASSERT_TRUE(cam) << cam.error().message;
        EXPECT_TRUE((*cam)->multiplanar());
        EXPECT_EQ((*cam)->formatName(), format);
        {
            auto started = (*cam)->start({8000, 1.0, 30.0});
            ASSERT_TRUE(started) << started.error().message;
        }
        expectFrames(**cam, 4);
    }
}

// vimc is a media-controller device: its video nodes stream only once the pipeline's formats
// are set up (libcamera does that); plain V4L2 must say so instead of failing obscurely.
TEST(V4l2Hil, SaysAMediaControllerPipelineNeedsSettingUp) {
    VL_REQUIRE_HIL();
    auto o = options("Raw Capture 0");
    o.pixelFormat = "RGB3";
    auto cam = hal::V4l2Camera::open(o, hal::MonotonicClock::instance());
    ASSERT_TRUE(cam) << cam.error().message;
    auto started = (*cam)->start({8000, 1.0, 30.0});
    if (started)
        GTEST_SKIP() << "this vimc streams without set-up";
    EXPECT_NE(started.error().message.find("media-ctl"), std::string::npos)
        << started.error().message;
}

TEST(V4l2Hil, BadNamesAndSizesAreReportedWithWhatThereIs) {
    VL_REQUIRE_HIL();
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    auto missing = hal::V4l2Camera::open(options("/dev/video99"), clock);
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("camera.left \"/dev/video99\""), std::string::npos)
        << missing.error().message;
    EXPECT_NE(missing.error().message.find("vivid-000-vid-cap"), std::string::npos)
        << "the message lists the devices there are: " << missing.error().message;

    auto ambiguous = hal::V4l2Camera::open(options("vivid"), clock);
    ASSERT_FALSE(ambiguous);
    EXPECT_NE(ambiguous.error().message.find("names 2 devices"), std::string::npos)
        << ambiguous.error().message;

    auto size = hal::V4l2Camera::open(options("vivid-000-vid-cap", {1000, 1000}), clock);
    ASSERT_FALSE(size);
    EXPECT_NE(size.error().message.find("camera.width/height 1000x1000"), std::string::npos)
        << size.error().message;
    EXPECT_NE(size.error().message.find("640x480"), std::string::npos) << size.error().message;

    auto o = options("vivid-000-vid-cap");
    o.pixelFormat = "MJPG";
    auto format = hal::V4l2Camera::open(o, clock);
    ASSERT_FALSE(format);
    EXPECT_NE(format.error().message.find("camera.pixel_format \"MJPG\""), std::string::npos)
        << format.error().message;
}

TEST(V4l2Hil, InterruptWakesABlockedCapture) {
    VL_REQUIRE_HIL();
    auto cam = hal::V4l2Camera::open(options("vivid-000-vid-cap"), hal::MonotonicClock::instance());
    ASSERT_TRUE(cam) << cam.error().message;
    ASSERT_TRUE((*cam)->start({8000, 1.0, 1.0})); // 1 fps: capture() would block for long
    hal::FrameSlot slot;
    slot.image.create((*cam)->size(), CV_8UC1);
    (void)(*cam)->capture(slot, 3000ms); // the first frame
    std::thread t([&] {
        std::this_thread::sleep_for(100ms);
        (*cam)->interrupt();
    });
    const auto t0 = std::chrono::steady_clock::now();
    auto r = (*cam)->capture(slot, 10000ms);
    t.join();
    ASSERT_TRUE(r) << r.error().message;
    if (*r == CaptureStatus::Frame) // a frame may just have come first
        r = (*cam)->capture(slot, 10000ms);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 3s);
}

TEST(V4l2Hil, SurvivesTheDeviceBeingUnboundAndRebound) {
    VL_REQUIRE_HIL();
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    auto cam = hal::V4l2Camera::open(options("vivid-000-vid-cap"), clock);
    ASSERT_TRUE(cam) << cam.error().message;
    {
        auto started = (*cam)->start({8000, 1.0, 30.0});
        ASSERT_TRUE(started) << started.error().message;
    }
    expectFrames(**cam, 3);
    hal::FrameSlot slot;
    slot.image.create((*cam)->size(), CV_8UC1);
    (void)(*cam)->capture(slot, 1000ms);
    const uint64_t before = slot.meta.sequence;

    ASSERT_TRUE(unbindPlatform("vivid", "vivid.0"));
    const auto t0 = std::chrono::steady_clock::now();
    Expected<CaptureStatus> r = CaptureStatus::Frame;
    while (r && std::chrono::steady_clock::now() - t0 < 3s)
        r = (*cam)->capture(slot, 500ms);
    ASSERT_FALSE(r) << "capture() went on after the device was unbound";
    EXPECT_NE(r.error().message.find("gone"), std::string::npos) << r.error().message;
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s) << "the loss is seen at once";
    (*cam)->stop();
    auto again = (*cam)->start({8000, 1.0, 30.0});
    ASSERT_FALSE(again);
    EXPECT_NE(again.error().message.find("camera.left \"vivid-000-vid-cap\""), std::string::npos)
        << again.error().message;

    ASSERT_TRUE(bindPlatform("vivid", "vivid.0"));
    ASSERT_TRUE(waitFor([] { return !videoNode("vivid-000-vid-cap").empty(); }, 5s));
    auto back = (*cam)->start({8000, 1.0, 30.0});
    ASSERT_TRUE(back) << back.error().message;
    ASSERT_TRUE((*cam)->capture(slot, 2000ms));
    EXPECT_GT(slot.meta.sequence, before) << "sequence numbers keep increasing over a restart";
    expectFrames(**cam, 3);
}

} // namespace
} // namespace vl::test::hil
