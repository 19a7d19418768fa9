// config.h - the whole configuration of veinlightd, one struct per TOML section.
//
// Defaults here are the device defaults; config/veinlight.toml documents every key in place
// and config_schema.cpp binds each field to its key with its type, range and unit.
#pragma once

#include <string>

#include "pipeline/segmentation/segmentation_params.h"
#include "pipeline/stereo/stereo_params.h"
#include "pipeline/structured_light/structured_light_params.h"

namespace vl::config {

struct CameraConfig {
    std::string backend = "libcamera"; // sim | replay | libcamera | v4l2
    std::string left;                  // device of the left camera; "" = first found
    std::string right;                 // device of the right camera; "" = second found
    int width = 1280;
    int height = 1024;
    std::string sync = "vblank"; // vblank: exposures triggered in dark refreshes; free: predicted
    double fps = 30.0;           // frame rate when free-running
    int readoutUs = 0;           // rolling-shutter readout time (0 = global shutter)
    int nirExposureUs = 8000;
    double nirGain = 2.0;
    int scanExposureUs = 6000;
    double scanGain = 1.0;
    int timeoutMs = 1000;             // no frame for this long = a stalled camera
    std::string pixelFormat = "auto"; // libcamera / v4l2: format name, or auto (best for gray)
    std::string replayDir;
    double replayFps = 30.0;

    bool operator==(const CameraConfig&) const = default;
};

struct SimConfig {
    int seed = 1;
    std::string motion = "demo"; // still | demo | moving
    double motionAmplitudeMm = 4.0;
    double stillS = 3.0;
    double movingS = 1.5;

    bool operator==(const SimConfig&) const = default;
};

struct GpioConfig {
    std::string backend = "gpiod"; // gpiod | sim | none
    std::string chip = "gpiochip0";
    std::string nirLeds = "NIR_LEDS"; // line name or offset
    bool nirLedsActiveLow = false;
    std::string trigger; // camera trigger line, "" = none
    bool triggerActiveLow = false;
    int ledSettleUs = 300;

    bool operator==(const GpioConfig&) const = default;
};

struct DisplayConfig {
    std::string backend = "kms"; // kms | png | null
    std::string dir = "/var/lib/veinlight/frames";
    int everyNth = 60;
    int width = 1280;
    int height = 720;
    double refreshHz = 60.0;
    int maxOverlayAgeMs = 150;
    std::string card = "auto";
    std::string connector = "auto";
    std::string mode = "auto";
    std::string kmsApi = "auto"; // auto | atomic | legacy

    bool operator==(const DisplayConfig&) const = default;
};

struct PipelineConfig {
    std::string calibration = "/var/lib/veinlight/calib.yaml";
    double budgetMs = 25.0;
    double pairToleranceMs = 4.0;
    int ringSlots = 4;
    double workingDistanceMm = 350.0;
    int threads = 2;
    std::string overlay = "stereo"; // stereo (3D, the 2D overlay as fallback) | 2d
    int stereoMinPairs = 12;        // fewer measured matches: the 2D overlay
    // The 2D overlay: each vein the left view found drawn as a band of this fraction of its
    // measured width along its centreline (0: the segmentation mask), placed this far under
    // the scanned skin (render/centerline_band.h, surface_warp.h).
    double overlay2dWidthScale = 0.6;
    double overlay2dVeinDepthMm = 2.0;
    // ... still through the scanned skin once the hand is off its scan by up to this shift in
    // the left view (0: through the plane; plane_overlay_pipeline.h).
    double overlay2dFollowMaxShiftPx = 160.0;
    // The 3D overlay of a resting hand: a pixel is shown when drawn in a majority of the last
    // overlaySteadyFrames frames (1: off), until the hand has moved by overlaySteadyMaxShiftPx
    // (render/steady_overlay.h).
    int overlaySteadyFrames = 3;
    double overlaySteadyMaxShiftPx = 1.0;
    // Every skin scan checks the calibration (veinlight calibrate check's measures, limits on
    // their medians); while the last one says it does not hold, no overlay that rests on it.
    bool checkCalibration = true;
    double calibrationMaxEpipolarPx = 1.0;
    double calibrationMaxProjectorPx = 1.5;

    bool operator==(const PipelineConfig&) const = default;
};

struct ScheduleConfig {
    int stillMs = 1500;
    double rescanS = 30.0;
    double rescanAfterMoveS = 5.0;
    double motionThresholdPx = 1.5;
    bool scanOnStart = true;
    int scanTimeoutMs = 4000;
    int pixelsPerCode = 2;

    bool operator==(const ScheduleConfig&) const = default;
};

struct LogConfig {
    std::string dir = "/var/log/veinlight";
    std::string level = "info";
    int fileMaxMb = 10;
    int fileCount = 5;
    std::string journal = "auto"; // auto | on | off

    bool operator==(const LogConfig&) const = default;
};

struct MetricsConfig {
    double intervalS = 5.0;
    std::string stateDir = "/var/lib/veinlight";
    bool recordScans = true; // keep the last skin scan as a capture directory in state_dir

    bool operator==(const MetricsConfig&) const = default;
};

// Supervised vessel classification on top of the IAS segmentation (pipeline/segmentation/
// vessel_classifier.h), for `veinlight segment` on images with a trained model; the daemon's
// NIR path does not use it.
struct ClassifierConfig {
    std::string model; // a model file (classifier_file.h); relative to the config file; "" = none

    bool operator==(const ClassifierConfig&) const = default;
};

struct Config {
    CameraConfig camera;
    SimConfig sim;
    GpioConfig gpio;
    DisplayConfig display;
    PipelineConfig pipeline;
    ScheduleConfig schedule;
    LogConfig log;
    MetricsConfig metrics;
    segmentation::SegmentationParams segmentation;
    ClassifierConfig classifier;
    structured_light::StructuredLightParams structuredLight;
    stereo::StereoParams stereo;

    bool operator==(const Config&) const = default;
};

} // namespace vl::config
