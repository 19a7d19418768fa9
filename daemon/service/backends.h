// backends.h - turns the [camera] [sim] [gpio] [display] [pipeline] sections into devices.
//
// Every backend is chosen here and nowhere else; an unknown or unavailable one is an error
// that names the key. The calibration is loaded here too: a missing or bad one is not fatal
// (the projector stays blank and the status says why), a missing device is (the service
// retries with back-off).
#pragma once

#include <memory>
#include <string>

#include "daemon/config/config.h"
#include "hal/core/camera.h"
#include "hal/core/clock.h"
#include "hal/core/display.h"
#include "hal/core/gpio.h"
#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/structured_light/gray_code_pattern.h"

namespace vl::sim {
class SimRig;
class LightTimeline;
} // namespace vl::sim

namespace vl::service {

struct Backends {
    std::unique_ptr<hal::Camera> left, right;
    std::unique_ptr<hal::Display> display;
    std::unique_ptr<hal::Gpio> gpio; // null with gpio.backend = "none"
    int ledLine = -1;
    int triggerLine = -1;

    geometry::Rig rig;
    bool calibrated = false;
    std::string calibrationProblem; // why not, for the log and the status

    structured_light::GrayCodeLayout scanLayout;
    // Kept alive for the simulated devices that share them.
    std::shared_ptr<sim::SimRig> simRig;
    std::shared_ptr<sim::LightTimeline> light;
};

Expected<Backends> createBackends(const config::Config& config, hal::Clock& clock);

} // namespace vl::service
