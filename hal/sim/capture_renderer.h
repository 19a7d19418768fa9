// capture_renderer.h - renders a complete capture directory (shared/spec/capture-format.md) of
// the simulated rig, with its ground truth in DIR/gt/ (docs/simulator.md).
//
// This is what `veinlight simulate` runs, and what tests call in-process to make their fixtures
// from seeds:
//   vl::sim::CaptureSpec spec;            // kind hand, seed 1, one NIR pair + the Gray set
//   spec.seed = 7;
//   if (auto s = vl::sim::renderCapture(spec, dir); !s) ... s.error().message ...
//   auto gt = vl::sim::GroundTruth::load(dir);    // ground_truth.h
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "hal/sim/scene_ablation.h"
#include "pipeline/base/expected.h"

namespace vl::sim {

enum class CaptureKind { Hand, Plane, Calib };
[[nodiscard]] const char* captureKindName(CaptureKind kind);
Expected<CaptureKind> parseCaptureKind(std::string_view name);

struct CaptureSpec {
    CaptureKind kind = CaptureKind::Hand;
    uint64_t seed = 1;
    // hand / plane: NIR frames (nir/left_NNNN.png ...) and the motion over them.
    int frames = 1;
    std::string motion = "still"; // still | tremor | moving | demo (motion_script.h)
    double motionAmplitudeMm = 4.0;
    double fps = 30.0;
    // plane: the angle between its normal and the rig's axis, and the direction of the tilt
    // axis (0 = about the baseline, 90 = about the vertical).
    double tiltDeg = 0;
    double tiltAzimuthDeg = 0;
    // calib: board poses, and whether CALIB/calib.yaml holds the true camera nodes (otherwise
    // only the sizes, so that the cameras get calibrated from the board images too).
    int poses = 8;
    bool calibIncludeCameras = false;
    int pixelsPerCode = 2;  // Gray-code stripe width (gray/patterns.yaml)
    SceneAblation without;  // hand: parts of the scene left out (scene_ablation.h)
    double handTurnDeg = 0; // hand: turned further about the rig's axis (SceneOptions)
    bool writeNir = true;   // hand / plane
    bool writeGray = true;  // hand / plane
    bool writeGroundTruth = true;
    cv::Size cameraSize{1280, 1024};
    cv::Size projectorSize{1280, 720};
    // Exposures of the NIR frames and, for hand captures, the Gray set (the daemon's defaults);
    // plane and calibration captures choose their Gray/board exposures like an auto-exposure
    // (the brightest white at about 200 DN).
    double nirExposureS = 0.008;
    double nirGain = 2.0;
    double scanExposureS = 0.006;
    double scanGain = 1.0;
};

// Checks a spec; errors are bad input and name the option.
Status validateCaptureSpec(const CaptureSpec& spec);

// Renders the capture into `out`, which must not exist or be an empty directory. The directory
// appears complete or not at all (it is rendered beside `out` and renamed into place).
Status renderCapture(const CaptureSpec& spec, const std::filesystem::path& out);

} // namespace vl::sim
