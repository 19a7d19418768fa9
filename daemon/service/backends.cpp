// backends.cpp
#include "daemon/service/backends.h"

#include "hal/drm/kms_display.h"
#include "hal/file/null_display.h"
#include "hal/file/png_display.h"
#include "hal/gpiod/gpiod_gpio.h"
#include "hal/io/calib_file.h"
#include "hal/io/capture_dir.h"
#include "hal/libcamera/libcamera_camera.h"
#include "hal/replay/replay_camera.h"
#include "hal/sim/light_timeline.h"
#include "hal/sim/projector_tap.h"
#include "hal/sim/sim_camera.h"
#include "hal/sim/sim_gpio.h"
#include "hal/sim/sim_rig.h"
#include "hal/v4l2/v4l2_camera.h"

namespace vl::service {

namespace {

std::vector<hal::GpioLineSpec> lineSpecs(const config::GpioConfig& g, int& ledLine,
                                         int& triggerLine) {
    std::vector<hal::GpioLineSpec> lines{{"nir_leds", g.nirLeds, g.nirLedsActiveLow}};
    ledLine = 0;
    triggerLine = -1;
    if (!g.trigger.empty()) {
        lines.push_back({"trigger", g.trigger, g.triggerActiveLow});
        triggerLine = 1;
    }
    return lines;
}

void loadCalibration(const config::Config& c, Backends& b, const io::Capture* replay) {
    if (!c.pipeline.calibration.empty()) {
        auto rig = io::readRig(c.pipeline.calibration);
        if (!rig) {
            b.calibrationProblem = "pipeline.calibration: " + rig.error().message;
            return;
        }
        b.rig = *rig;
    } else if (b.simRig) {
        b.rig = b.simRig->calibration();
    } else if (replay) {
        auto rig = replay->calib.rig((replay->root / "calib.yaml").string());
        if (!rig) {
            b.calibrationProblem = rig.error().message;
            return;
        }
        b.rig = *rig;
    } else {
        b.calibrationProblem = "pipeline.calibration is empty";
        return;
    }
    if (!b.rig.hasProjector()) {
        b.calibrationProblem =
            "the calibration has no projector (run veinlight calibrate projector)";
        return;
    }
    b.calibrated = true;
}

// The two cameras of a real rig. Both are opened here so that a missing one, a wrong size or
// format is an error at start-up naming its key; the service retries with back-off.
Status openHardwareCameras(const config::Config& c, hal::Clock& clock, Backends& b) {
    const cv::Size frameSize(c.camera.width, c.camera.height);
    // Neither libcamera 0.0.3 nor plain V4L2 can trigger a sensor: exposures land in the dark
    // refreshes only if the sensors' trigger inputs are wired to gpio.trigger.
    const bool wiredTrigger = c.gpio.backend == "gpiod" && !c.gpio.trigger.empty();
    if (c.camera.sync == "vblank" && !wiredTrigger)
        return Error::badInput(
            "camera.sync \"vblank\": camera.backend \"" + c.camera.backend +
            "\" cannot trigger the sensors by itself; set gpio.trigger to the line wired to "
            "their trigger inputs, or camera.sync = \"free\" for free-running sensors");
    const std::string keys[2] = {"camera.left", "camera.right"};
    const std::string ids[2] = {c.camera.left, c.camera.right};
    std::unique_ptr<hal::Camera> cams[2];
    std::string devices[2];
    for (int i = 0; i < 2; ++i) {
        if (c.camera.backend == "v4l2") {
            hal::V4l2CameraOptions o;
            o.key = keys[i];
            o.device = ids[i];
            o.index = i;
            o.size = frameSize;
            o.pixelFormat = c.camera.pixelFormat;
            o.externalTrigger = wiredTrigger;
            auto cam = hal::V4l2Camera::open(o, clock);
            if (!cam)
                return cam.error();
            devices[i] = (*cam)->devicePath();
            cams[i] = std::move(*cam);
        } else {
            if (i == 1 && !devices[0].empty() && ids[1] == devices[0])
                return Error::badInput("camera.right \"" + ids[1] +
                                       "\": the same camera as camera.left");
            hal::LibcameraCameraOptions o;
            o.key = keys[i];
            o.id = ids[i];
            o.index = i;
            o.size = frameSize;
            o.pixelFormat = c.camera.pixelFormat;
            o.externalTrigger = wiredTrigger;
            auto cam = hal::LibcameraCamera::open(o, clock);
            if (!cam)
                return cam.error();
            devices[i] = (*cam)->cameraId();
            cams[i] = std::move(*cam);
        }
        if (i == 1 && devices[1] == devices[0])
            return Error::badInput(keys[1] + " \"" + ids[1] + "\": " + devices[1] +
                                   " is camera.left already; name each camera");
    }
    b.left = std::move(cams[0]);
    b.right = std::move(cams[1]);
    return {};
}

} // namespace

Expected<Backends> createBackends(const config::Config& c, hal::Clock& clock) {
    Backends b;
    const cv::Size frameSize(c.camera.width, c.camera.height);
    const cv::Size projSize(c.display.width, c.display.height);
    const bool triggered = c.camera.sync == "vblank";
    std::optional<io::Capture> replay;

    // Cameras.
    if (c.camera.backend == "sim") {
        sim::SimRigOptions o;
        o.seed = c.sim.seed;
        o.motion = c.sim.motion;
        o.motionAmplitudeMm = c.sim.motionAmplitudeMm;
        o.stillS = c.sim.stillS;
        o.movingS = c.sim.movingS;
        o.cameraSize = frameSize;
        o.projectorSize = projSize;
        auto rig = sim::SimRig::tryCreate(o);
        if (!rig)
            return rig.error().in("camera.backend sim");
        b.simRig = std::move(*rig);
        b.light = std::make_shared<sim::LightTimeline>(projSize);
        const int64_t epoch = clock.nowNs();
        b.left = std::make_unique<sim::SimCamera>(b.simRig, io::View::Left, b.light, clock, epoch);
        b.right =
            std::make_unique<sim::SimCamera>(b.simRig, io::View::Right, b.light, clock, epoch);
    } else if (c.camera.backend == "replay") {
        if (c.camera.replayDir.empty())
            return Error::badInput("camera.replay_dir: must name a capture directory");
        auto cap = io::openCapture(c.camera.replayDir);
        if (!cap)
            return cap.error().in("camera.replay_dir");
        replay = *cap;
        for (io::View v : {io::View::Left, io::View::Right}) {
            auto cam = hal::ReplayCamera::open(*replay, v, clock, c.camera.replayFps, triggered);
            if (!cam)
                return cam.error().in("camera.replay_dir");
            (v == io::View::Left ? b.left : b.right) = std::move(*cam);
        }
        if (b.left->size() != frameSize)
            return Error::badInput(
                "camera.width/height: " + std::to_string(frameSize.width) + "x" +
                std::to_string(frameSize.height) + " but the replayed capture is " +
                std::to_string(b.left->size().width) + "x" + std::to_string(b.left->size().height));
    } else if (c.camera.backend == "libcamera" || c.camera.backend == "v4l2") {
        if (auto s = openHardwareCameras(c, clock, b); !s)
            return s.error();
    } else {
        return Error::failed("camera.backend \"" + c.camera.backend +
                             "\": this build has no such camera backend");
    }

    // GPIO.
    std::vector<hal::GpioLineSpec> lines = lineSpecs(c.gpio, b.ledLine, b.triggerLine);
    if (c.gpio.backend == "sim") {
        b.gpio = std::make_unique<sim::SimGpio>(std::move(lines), clock, b.light);
    } else if (c.gpio.backend == "gpiod") {
        auto g = hal::GpiodGpio::open(c.gpio.chip, std::move(lines), clock);
        if (!g)
            return g.error();
        b.gpio = std::move(*g);
    } else if (c.gpio.backend == "none") {
        b.ledLine = b.triggerLine = -1;
    } else {
        return Error::failed("gpio.backend \"" + c.gpio.backend +
                             "\": this build has no such GPIO backend");
    }

    // Display.
    std::unique_ptr<hal::Display> display;
    if (c.display.backend == "png") {
        auto png = hal::PngDisplay::open(clock, c.display.dir, projSize, c.display.refreshHz,
                                         c.display.everyNth);
        if (!png)
            return png.error();
        display = std::move(*png);
    } else if (c.display.backend == "null") {
        display = std::make_unique<hal::NullDisplay>(clock, projSize, c.display.refreshHz);
    } else if (c.display.backend == "kms") {
        hal::KmsOptions o;
        o.card = c.display.card;
        o.connector = c.display.connector;
        o.mode = c.display.mode;
        o.api = c.display.kmsApi;
        auto kms = hal::KmsDisplay::open(o, clock);
        if (!kms)
            return kms.error();
        display = std::move(*kms);
    } else {
        return Error::failed("display.backend \"" + c.display.backend +
                             "\": this build has no such display backend");
    }
    if (b.light) // the simulated cameras see what the projector shows
        display = std::make_unique<sim::ProjectorTap>(std::move(display), b.light);
    b.display = std::move(display);

    loadCalibration(c, b, replay ? &*replay : nullptr);
    if (b.calibrated && b.rig.projector->size != b.display->size()) {
        b.calibrated = false;
        b.calibrationProblem = "the calibrated projector is " +
                               std::to_string(b.rig.projector->size.width) + "x" +
                               std::to_string(b.rig.projector->size.height) +
                               " but the display is " + std::to_string(b.display->size().width) +
                               "x" + std::to_string(b.display->size().height);
    }
    if (b.calibrated && b.rig.left.size != frameSize) {
        b.calibrated = false;
        b.calibrationProblem =
            "the calibrated cameras are " + std::to_string(b.rig.left.size.width) + "x" +
            std::to_string(b.rig.left.size.height) + " but camera.width/height " + "are " +
            std::to_string(frameSize.width) + "x" + std::to_string(frameSize.height);
    }
    b.scanLayout =
        replay && replay->gray
            ? *replay->gray
            : structured_light::GrayCodeLayout(b.display->size(), c.schedule.pixelsPerCode);
    return b;
}

} // namespace vl::service
