// The libcamera camera on vimc (libcamera 0.0.3 shows its 'Sensor B'): stream, frames and
// timestamps, exposure changes while running, interrupt, errors naming the key, and the
// camera unbound and bound again (no udevd in the VM: the manager enumerates afresh).
#include <thread>

#include <gtest/gtest.h>

#include "hal/core/clock.h"
#include "hal/libcamera/libcamera_camera.h"
#include "hal/libcamera/libcamera_manager.h"
#include "tests/hil/camera_checks.h"
#include "tests/hil/hil_env.h"

namespace vl::test::hil {
namespace {

using namespace std::chrono_literals;

hal::LibcameraCameraOptions options(const std::string& id = "") {
    hal::LibcameraCameraOptions o;
    o.key = "camera.left";
    o.id = id;
    o.size = {480, 360}; // libcamera's vimc wants widths in multiples of 6
    return o;
}

TEST(LibcameraHil, ListsVimcAndCapturesGrayFromIt) {
    VL_REQUIRE_HIL();
    auto manager = hal::LibcameraManager::instance();
    ASSERT_TRUE(manager) << manager.error().message;
    const auto cams = (*manager)->cameras();
    ASSERT_EQ(cams.size(), 1u);
    EXPECT_NE(cams[0].id.find("vimc"), std::string::npos) << cams[0].id;

    auto cam = hal::LibcameraCamera::open(options(cams[0].id), hal::MonotonicClock::instance());
    ASSERT_TRUE(cam) << cam.error().message;
    std::printf("%s, controls: %s\n", (*cam)->describe().c_str(),
                (*cam)->controlsApplied().c_str());
    auto s = (*cam)->start({8000, 1.0, 30.0});
    ASSERT_TRUE(s) << s.error().message;
    expectFrames(**cam, 8);
    (*cam)->stop();
    // And again: stop() + start() is how the runtime restarts a stalled camera.
    s = (*cam)->start({8000, 1.0, 30.0});
    ASSERT_TRUE(s) << s.error().message;
    expectFrames(**cam, 3);
}

TEST(LibcameraHil, TakesExposureChangesWhileRunning) {
    VL_REQUIRE_HIL();
    auto cam = hal::LibcameraCamera::open(options(), hal::MonotonicClock::instance());
    ASSERT_TRUE(cam) << cam.error().message;
    ASSERT_TRUE((*cam)->start({8000, 2.0, 30.0}));
    hal::FrameSlot slot;
    slot.image.create((*cam)->size(), CV_8UC1);
    for (int i = 0; i < 6; ++i) {
        ASSERT_TRUE((*cam)->setExposure({i % 2 ? 6000 : 8000, i % 2 ? 1.0 : 2.0, 30.0}));
        auto r = (*cam)->capture(slot, 3000ms);
        ASSERT_TRUE(r) << r.error().message;
        EXPECT_EQ(*r, hal::CaptureStatus::Frame);
    }
}

TEST(LibcameraHil, InterruptWakesABlockedCapture) {
    VL_REQUIRE_HIL();
    auto cam = hal::LibcameraCamera::open(options(), hal::MonotonicClock::instance());
    ASSERT_TRUE(cam) << cam.error().message;
    ASSERT_TRUE((*cam)->start({8000, 1.0, 30.0}));
    hal::FrameSlot slot;
    slot.image.create((*cam)->size(), CV_8UC1);
    ASSERT_TRUE((*cam)->capture(slot, 3000ms));
    (*cam)->interrupt();
    Expected<hal::CaptureStatus> r = hal::CaptureStatus::Frame;
    for (int i = 0; i < 5 && r && *r == hal::CaptureStatus::Frame; ++i)
        r = (*cam)->capture(slot, 3000ms);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(*r, hal::CaptureStatus::Interrupted);
}

TEST(LibcameraHil, NamesTheKeyOfAMissingCamera) {
    VL_REQUIRE_HIL();
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    auto missing = hal::LibcameraCamera::open(options("/base/i2c@1/imx296@1a"), clock);
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("camera.left \"/base/i2c@1/imx296@1a\""),
              std::string::npos)
        << missing.error().message;
    EXPECT_NE(missing.error().message.find("vimc"), std::string::npos)
        << "lists the cameras: " << missing.error().message;

    auto first = hal::LibcameraCamera::open(options(), clock);
    ASSERT_TRUE(first) << first.error().message;
    auto o = options();
    o.key = "camera.right";
    o.index = 1;
    auto second = hal::LibcameraCamera::open(o, clock);
    ASSERT_FALSE(second);
    EXPECT_NE(second.error().message.find("camera.right: empty, so the second"), std::string::npos)
        << second.error().message;

    auto size = options();
    size.size = {20000 / 4, 4000};
    auto big = hal::LibcameraCamera::open(size, clock);
    ASSERT_FALSE(big) << "the camera is held by `first`, or the size is refused";
}

TEST(LibcameraHil, RecoversAfterTheCameraIsUnboundAndRebound) {
    VL_REQUIRE_HIL();
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    auto cam = hal::LibcameraCamera::open(options(), clock);
    ASSERT_TRUE(cam) << cam.error().message;
    ASSERT_TRUE((*cam)->start({8000, 1.0, 30.0}));
    expectFrames(**cam, 2);

    ASSERT_TRUE(unbindPlatform("vimc", "vimc.0"));
    hal::FrameSlot slot;
    slot.image.create((*cam)->size(), CV_8UC1);
    // udev tells libcamera, which tells the camera: capture() fails naming it. (A frame or a
    // timeout may come first.)
    const auto t0 = std::chrono::steady_clock::now();
    Expected<hal::CaptureStatus> r = hal::CaptureStatus::Timeout;
    while (r && std::chrono::steady_clock::now() - t0 < 10s)
        r = (*cam)->capture(slot, 200ms);
    ASSERT_FALSE(r) << "capture() went on after the camera was unbound";
    EXPECT_NE(r.error().message.find("gone"), std::string::npos) << r.error().message;
    std::printf("the loss was reported after %.2f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    (*cam)->stop();
    EXPECT_FALSE((*cam)->start({8000, 1.0, 30.0})) << "started a camera that is not there";

    ASSERT_TRUE(bindPlatform("vimc", "vimc.0"));
    Status s = Error::failed("not tried");
    ASSERT_TRUE(waitFor(
        [&] {
            return static_cast<bool>(s = (*cam)->start({8000, 1.0, 30.0}));
        },
        15s))
        << s.error().message;
    expectFrames(**cam, 3);
}

} // namespace
} // namespace vl::test::hil
