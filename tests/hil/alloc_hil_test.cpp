// "No allocation per frame" on the real drivers: V4L2 captures, KMS flips and GPIO switches in
// steady state, counted by replacing operator new in this binary (its own, for that reason).
// Only the calling thread is counted. libcamera allocates inside Request::reuse() and
// Camera::queueRequest() (a message to its thread); that count is printed, not asserted.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "hal/core/clock.h"
#include "hal/drm/kms_display.h"
#include "hal/gpiod/gpiod_gpio.h"
#include "hal/libcamera/libcamera_camera.h"
#include "hal/v4l2/v4l2_camera.h"
#include "tests/hil/hil_env.h"

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
thread_local bool t_counting = false;
thread_local uint64_t t_allocations = 0;
} // namespace

void* operator new(std::size_t n) {
    if (t_counting)
        ++t_allocations;
    if (void* p = std::malloc(n ? n : 1))
        return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
    return operator new(n);
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete[](void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
    std::free(p);
}

namespace vl::test::hil {
namespace {

using namespace std::chrono_literals;

struct Counting {
    Counting() {
        t_allocations = 0;
        t_counting = true;
    }
    ~Counting() { t_counting = false; }
    uint64_t count() const { return t_allocations; }
};

TEST(AllocationHil, V4l2CapturesAllocateNothing) {
    VL_REQUIRE_HIL();
    spdlog::set_level(spdlog::level::off);
    for (const char* node : {"vivid-000-vid-cap", "vivid-001-vid-cap"}) {
        hal::V4l2CameraOptions o;
        o.device = node;
        o.size = {640, 480};
        o.pixelFormat = "YUYV"; // a conversion, not a plain copy
        auto cam = hal::V4l2Camera::open(o, hal::MonotonicClock::instance());
        ASSERT_TRUE(cam) << cam.error().message;
        ASSERT_TRUE((*cam)->start({8000, 1.0, 30.0}));
        hal::FrameSlot slot;
        slot.image.create((*cam)->size(), CV_8UC1);
        for (int i = 0; i < 3; ++i)
            ASSERT_TRUE((*cam)->capture(slot, 2000ms));
        int frames = 0;
        uint64_t allocations = 0;
        {
            Counting c;
            for (int i = 0; i < 30; ++i) {
                auto r = (*cam)->capture(slot, 2000ms);
                frames += r && *r == hal::CaptureStatus::Frame;
            }
            allocations = c.count();
        }
        EXPECT_EQ(frames, 30) << node;
        EXPECT_EQ(allocations, 0u) << node << ": allocations over 30 frames";
    }
}

TEST(AllocationHil, KmsFlipsAndGpioSwitchesAllocateNothing) {
    VL_REQUIRE_HIL();
    spdlog::set_level(spdlog::level::off);
    hal::MonotonicClock& clock = hal::MonotonicClock::instance();
    for (const char* api : {"atomic", "legacy"}) {
        hal::KmsOptions o;
        o.api = api;
        auto d = hal::KmsDisplay::open(o, clock);
        ASSERT_TRUE(d) << d.error().message;
        cv::Mat frame((*d)->size(), CV_8UC3, cv::Scalar(10, 200, 30));
        for (int i = 0; i < 4; ++i)
            ASSERT_TRUE((*d)->show(frame));
        uint64_t allocations = 0;
        {
            Counting c;
            for (int i = 0; i < 20; ++i)
                ASSERT_TRUE(i % 2 ? (*d)->show(frame) : (*d)->blank());
            allocations = c.count();
        }
        EXPECT_EQ(allocations, 0u) << api << ": allocations over 20 flips";
    }
    auto g = hal::GpiodGpio::open("veinlight-hil", {{"nir_leds", "NIR_LEDS", false}}, clock);
    ASSERT_TRUE(g) << g.error().message;
    uint64_t allocations = 0;
    {
        Counting c;
        for (int i = 0; i < 200; ++i)
            ASSERT_TRUE((*g)->set(0, i % 2 == 0));
        allocations = c.count();
    }
    EXPECT_EQ(allocations, 0u) << "allocations over 200 GPIO switches";
}

TEST(AllocationHil, LibcameraCapturesAreCounted) {
    VL_REQUIRE_HIL();
    spdlog::set_level(spdlog::level::off);
    hal::LibcameraCameraOptions o;
    o.size = {480, 360};
    auto cam = hal::LibcameraCamera::open(o, hal::MonotonicClock::instance());
    ASSERT_TRUE(cam) << cam.error().message;
    ASSERT_TRUE((*cam)->start({8000, 1.0, 30.0}));
    hal::FrameSlot slot;
    slot.image.create((*cam)->size(), CV_8UC1);
    for (int i = 0; i < 3; ++i)
        ASSERT_TRUE((*cam)->capture(slot, 3000ms));
    int frames = 0;
    uint64_t allocations = 0;
    {
        Counting c;
        for (int i = 0; i < 20; ++i) {
            auto r = (*cam)->capture(slot, 3000ms);
            frames += r && *r == hal::CaptureStatus::Frame;
        }
        allocations = c.count();
    }
    std::printf("libcamera: %llu allocations in the capture thread over %d frames (inside "
                "libcamera's reuse/queueRequest)\n",
                static_cast<unsigned long long>(allocations), frames);
    EXPECT_EQ(frames, 20);
}

} // namespace
} // namespace vl::test::hil
