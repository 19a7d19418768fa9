// config_schema.cpp - every key veinlight accepts, with type, range, unit and a one-line doc.
// config/veinlight.toml carries the longer explanation of each; a test keeps the two in step.
#include "daemon/config/config_schema.h"

#include "daemon/config/segmentation_section.h"
#include "daemon/config/stereo_section.h"
#include "daemon/config/structured_light_section.h"

namespace vl::config {

namespace {

void bindCamera(SectionSchema& s, CameraConfig& c) {
    s.add("backend", c.backend).oneOf({"sim", "replay", "libcamera", "v4l2"}).doc("camera backend");
    s.add("left", c.left).doc("left camera: libcamera id, V4L2 path or card name; empty = first");
    s.add("right", c.right).doc("right camera; empty = second");
    s.add("width", c.width).range(64, 8192).unit("px").doc("frame width");
    s.add("height", c.height).range(64, 8192).unit("px").doc("frame height");
    s.add("sync", c.sync).oneOf({"vblank", "free"}).doc("how exposures avoid projector light");
    s.add("fps", c.fps).range(1.0, 240.0).unit("Hz").doc("frame rate when free-running");
    s.add("readout_us", c.readoutUs).range(0, 100000).unit("us").doc("rolling-shutter readout");
    s.add("nir_exposure_us", c.nirExposureUs).range(20, 200000).unit("us").doc("NIR exposure");
    s.add("nir_gain", c.nirGain).range(1.0, 64.0).doc("NIR analogue gain");
    s.add("scan_exposure_us", c.scanExposureUs).range(20, 200000).unit("us").doc("scan exposure");
    s.add("scan_gain", c.scanGain).range(1.0, 64.0).doc("scan analogue gain");
    s.add("timeout_ms", c.timeoutMs).range(50, 60000).unit("ms").doc("stall detection");
    s.add("pixel_format", c.pixelFormat).nonEmpty().doc("libcamera/v4l2 pixel format or auto");
    s.add("replay_dir", c.replayDir).doc("capture directory played by the replay backend");
    s.add("replay_fps", c.replayFps).range(0.1, 240.0).unit("Hz").doc("replay frame rate");
}

void bindSim(SectionSchema& s, SimConfig& c) {
    s.add("seed", c.seed).range(0, 1000000).doc("scene seed");
    s.add("motion", c.motion).oneOf({"still", "demo", "moving"}).doc("motion script");
    s.add("motion_amplitude_mm", c.motionAmplitudeMm).range(0.0, 50.0).unit("mm").doc("motion");
    s.add("still_s", c.stillS).range(0.1, 3600.0).unit("s").doc("still phase of the demo script");
    s.add("moving_s", c.movingS).range(0.1, 3600.0).unit("s").doc("moving phase of the demo");
}

void bindGpio(SectionSchema& s, GpioConfig& c) {
    s.add("backend", c.backend).oneOf({"gpiod", "sim", "none"}).doc("GPIO backend");
    s.add("chip", c.chip).nonEmpty().doc("GPIO chip: label, name or /dev path");
    s.add("nir_leds", c.nirLeds).nonEmpty().doc("NIR LED line: name or offset");
    s.add("nir_leds_active_low", c.nirLedsActiveLow).doc("LED line is active low");
    s.add("trigger", c.trigger).doc("camera trigger line: name or offset; empty = none");
    s.add("trigger_active_low", c.triggerActiveLow).doc("trigger line is active low");
    s.add("led_settle_us", c.ledSettleUs).range(0, 100000).unit("us").doc("LED rise time");
}

void bindDisplay(SectionSchema& s, DisplayConfig& c) {
    s.add("backend", c.backend).oneOf({"kms", "png", "null"}).doc("projector output");
    s.add("dir", c.dir).doc("folder the png display writes to");
    s.add("every_nth", c.everyNth).range(1, 100000).doc("png display: write every Nth frame");
    s.add("width", c.width).range(64, 8192).unit("px").doc("png/null display width");
    s.add("height", c.height).range(64, 8192).unit("px").doc("png/null display height");
    s.add("refresh_hz", c.refreshHz).range(1.0, 240.0).unit("Hz").doc("png/null refresh rate");
    s.add("max_overlay_age_ms", c.maxOverlayAgeMs).range(10, 5000).unit("ms").doc("staleness");
    s.add("card", c.card).nonEmpty().doc("DRM card path or auto");
    s.add("connector", c.connector).nonEmpty().doc("DRM connector name or auto");
    s.add("mode", c.mode).nonEmpty().doc("mode WIDTHxHEIGHT[@HZ] or auto");
    s.add("kms_api", c.kmsApi).oneOf({"auto", "atomic", "legacy"}).doc("KMS modesetting API");
}

void bindPipeline(SectionSchema& s, PipelineConfig& c) {
    s.add("calibration", c.calibration).doc("calib.yaml; empty with the sim camera = the truth");
    s.add("budget_ms", c.budgetMs).range(1.0, 1000.0).unit("ms").doc("worker budget per frame");
    s.add("pair_tolerance_ms", c.pairToleranceMs).range(0.0, 100.0).unit("ms").doc("pairing");
    s.add("ring_slots", c.ringSlots).range(2, 64).doc("frame slots per ring");
    s.add("working_distance_mm", c.workingDistanceMm).range(50.0, 2000.0).unit("mm").doc("plane");
    s.add("threads", c.threads).range(1, 16).doc("worker threads for the two views");
    s.add("overlay", c.overlay).oneOf({"stereo", "2d"}).doc("3D veins, or the 2D overlay only");
    s.add("stereo_min_pairs", c.stereoMinPairs)
        .range(0, 100000)
        .doc("fewer measured matches: 2D overlay");
    s.add("overlay_2d_width_scale", c.overlay2dWidthScale)
        .range(0.0, 2.0)
        .doc("2D overlay band width / vein width; 0 = the mask");
    s.add("overlay_2d_vein_depth_mm", c.overlay2dVeinDepthMm)
        .range(0.0, 10.0)
        .unit("mm")
        .doc("2D overlay: the veins' depth under the scanned skin");
    s.add("overlay_2d_follow_max_shift_px", c.overlay2dFollowMaxShiftPx)
        .range(0.0, 500.0)
        .unit("px")
        .doc("2D overlay: through the skin off its scan up to this shift; 0 = the plane");
    s.add("overlay_steady_frames", c.overlaySteadyFrames)
        .range(1, 8)
        .doc("resting hand: the majority vote's frames; 1 = off");
    s.add("overlay_steady_max_shift_px", c.overlaySteadyMaxShiftPx)
        .range(0.0, 100.0)
        .unit("px")
        .doc("resting hand: the shift that restarts the vote");
    s.add("check_calibration", c.checkCalibration).doc("check the calibration on every scan");
    s.add("calibration_max_epipolar_px", c.calibrationMaxEpipolarPx)
        .range(0.01, 100.0)
        .unit("px")
        .doc("limit on the left-right epipolar median");
    s.add("calibration_max_projector_px", c.calibrationMaxProjectorPx)
        .range(0.01, 100.0)
        .unit("px")
        .doc("limit on the projector epipolar and reprojection medians");
}

void bindSchedule(SectionSchema& s, ScheduleConfig& c) {
    s.add("still_ms", c.stillMs).range(0, 600000).unit("ms").doc("stillness before a scan");
    s.add("rescan_s", c.rescanS).range(0.0, 86400.0).unit("s").doc("scan age that asks a rescan");
    s.add("rescan_after_move_s", c.rescanAfterMoveS)
        .range(0.0, 86400.0)
        .unit("s")
        .doc("after the hand moved: the soonest next scan");
    s.add("motion_threshold_px", c.motionThresholdPx).range(0.0, 100.0).unit("px").doc("motion");
    s.add("scan_on_start", c.scanOnStart).doc("scan as soon as the hand is still after start");
    s.add("scan_timeout_ms", c.scanTimeoutMs).range(100, 60000).unit("ms").doc("scan timeout");
    s.add("pixels_per_code", c.pixelsPerCode).range(1, 64).unit("px").doc("Gray stripe width");
}

void bindLog(SectionSchema& s, LogConfig& c) {
    s.add("dir", c.dir).nonEmpty().doc("folder of the rotating log files");
    s.add("level", c.level)
        .oneOf({"trace", "debug", "info", "warn", "error", "critical", "off"})
        .doc("log level");
    s.add("file_max_mb", c.fileMaxMb).range(1, 1024).unit("MiB").doc("size of one log file");
    s.add("file_count", c.fileCount).range(1, 100).doc("rotated files kept");
    s.add("journal", c.journal).oneOf({"auto", "on", "off"}).doc("log to journald");
}

void bindMetrics(SectionSchema& s, MetricsConfig& c) {
    s.add("interval_s", c.intervalS).range(0.2, 3600.0).unit("s").doc("metrics period");
    s.add("state_dir", c.stateDir).nonEmpty().doc("folder of status.json");
    s.add("record_scans", c.recordScans).doc("keep the last scan as a capture in state_dir");
}

void bindClassifier(SectionSchema& s, ClassifierConfig& c) {
    s.add("model", c.model).doc("trained model file for `veinlight segment`; \"\" = none");
}

} // namespace

Schema buildSchema(Config& c) {
    Schema schema;
    bindCamera(schema.section("camera", "the two NIR cameras"), c.camera);
    bindSim(schema.section("sim", "the simulated rig (camera.backend = \"sim\")"), c.sim);
    bindGpio(schema.section("gpio", "LED and trigger lines"), c.gpio);
    bindDisplay(schema.section("display", "the projector"), c.display);
    bindPipeline(schema.section("pipeline", "the worker"), c.pipeline);
    bindSchedule(schema.section("schedule", "modes and skin scans"), c.schedule);
    bindLog(schema.section("log", "logging"), c.log);
    bindMetrics(schema.section("metrics", "metrics and status"), c.metrics);
    bindSegmentation(schema.section("segmentation", "vein segmentation"), c.segmentation);
    bindClassifier(schema.section("classifier", "supervised vessel classification"), c.classifier);
    bindStructuredLight(schema.section("structured_light", "skin scans (Gray codes)"),
                        c.structuredLight);
    bindStereo(schema.section("stereo", "the 3D veins (matching, fitting, tracking)"), c.stereo);
    return schema;
}

} // namespace vl::config
