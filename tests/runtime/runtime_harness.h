// runtime_harness.h - a Runtime built on fake devices, for the thread tests.
#pragma once

#include <memory>

#include "daemon/service/runtime.h"
#include "hal/sim/sim_gpio.h"
#include "tests/runtime/fake_devices.h"

namespace vl::test {

struct Harness {
    FakeCamera* left = nullptr;
    FakeCamera* right = nullptr;
    RecordingDisplay* display = nullptr;
    sim::SimGpio* gpio = nullptr;
    std::unique_ptr<service::Runtime> runtime;
};

inline config::Config harnessConfig() {
    config::Config c;
    c.camera.timeoutMs = 300;
    c.camera.nirExposureUs = 6000;
    c.camera.scanExposureUs = 4000;
    c.display.maxOverlayAgeMs = 200;
    c.schedule.scanOnStart = false;
    c.schedule.rescanS = 3600;
    c.schedule.stillMs = 200;
    c.pipeline.ringSlots = 4;
    c.gpio.ledSettleUs = 1000;
    return c;
}

inline Harness makeHarness(const config::Config& c, hal::Clock& clock,
                           cv::Size camSize = {320, 256}, cv::Size projSize = {160, 90}) {
    Harness h;
    service::Backends b;
    auto l = std::make_unique<FakeCamera>(camSize, clock);
    auto r = std::make_unique<FakeCamera>(camSize, clock);
    auto d = std::make_unique<RecordingDisplay>(clock, projSize, 60.0);
    auto g = std::make_unique<sim::SimGpio>(
        std::vector<hal::GpioLineSpec>{{"nir_leds", "0", false}}, clock, nullptr);
    h.left = l.get();
    h.right = r.get();
    h.display = d.get();
    h.gpio = g.get();
    b.left = std::move(l);
    b.right = std::move(r);
    b.display = std::move(d);
    b.gpio = std::move(g);
    b.ledLine = 0;
    b.calibrated = true;
    b.scanLayout = structured_light::GrayCodeLayout(projSize, 4);
    h.runtime = std::make_unique<service::Runtime>(
        std::move(b), std::make_unique<FixedOverlayPipeline>(), c, clock);
    return h;
}

} // namespace vl::test
