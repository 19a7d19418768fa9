// camera_checks.cpp
#include "tests/hil/camera_checks.h"

#include <gtest/gtest.h>

#include "hal/core/clock.h"

namespace vl::test::hil {

void expectFrames(hal::Camera& cam, int n) {
    hal::FrameSlot slot;
    slot.image.create(cam.size(), CV_8UC1);
    uint64_t lastSeq = 0;
    int64_t lastTs = 0;
    for (int i = 0; i < n; ++i) {
        auto r = cam.capture(slot, std::chrono::milliseconds(2000));
        ASSERT_TRUE(r) << r.error().message;
        ASSERT_EQ(*r, hal::CaptureStatus::Frame) << "frame " << i;
        EXPECT_EQ(slot.image.size(), cam.size());
        EXPECT_EQ(slot.image.type(), CV_8UC1);
        EXPECT_GT(slot.meta.sequence, lastSeq);
        EXPECT_GT(slot.meta.timestampNs, lastTs);
        const int64_t now = hal::MonotonicClock::instance().nowNs();
        EXPECT_LE(slot.meta.timestampNs, now);
        EXPECT_GT(slot.meta.timestampNs, now - 2 * hal::kNsPerS) << "not CLOCK_MONOTONIC?";
        lastSeq = slot.meta.sequence;
        lastTs = slot.meta.timestampNs;
    }
    double lo = 0, hi = 0;
    cv::minMaxLoc(slot.image, &lo, &hi);
    EXPECT_GT(hi - lo, 50.0) << "a flat image";
}

} // namespace vl::test::hil
