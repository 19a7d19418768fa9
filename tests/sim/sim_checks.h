// sim_checks.h - measurements the simulator's tests make on rendered captures: triangulating
// the true 2D centrelines, decoding the Gray codes with a plain decoder, and scoring a plain
// single-scale ridge filter against the vein masks.
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "hal/sim/capture_renderer.h"

namespace vl::sim::test {

// A small hand capture (640x512 cameras, 640x360 projector): same rig and hand as full size,
// a quarter of the pixels.
CaptureSpec smallHandSpec(uint64_t seed);

// The capture of `spec`, rendered once per build of the test binary and shared by its test
// processes (ctest runs each test in a process of its own): under the build tree, keyed by
// `name` and the binary's modification time.
std::filesystem::path cachedCapture(const std::string& name, const CaptureSpec& spec);

struct TriangulationResult {
    int points = 0;        // centreline points visible in both views
    double maxErrorMm = 0; // |triangulated - true|
    double meanErrorMm = 0;
};
// Triangulates every 3D centreline point visible in both views from the sub-pixel centrelines
// in gt/centrelines_2d.json (frame `frame`), with calib.yaml of the capture, against gt/veins.json.
TriangulationResult triangulateTrueCentrelines(const std::filesystem::path& capture, int frame = 0);

struct DecodeResult {
    int litHandPixels = 0;      // hand pixels the projector lights (ground truth), sampled
    double withinOneStripe = 0; // share decoded to the true stripe or a neighbour, both axes
    double exactStripe = 0;     // share decoded to the true stripe, both axes
};
// Decodes gray/ of the left view with a plain decoder (bit = pos > neg, lit = white - black >=
// 10) and compares every `step`-th lit hand pixel with the true projector pixel.
DecodeResult decodeAgainstTruth(const std::filesystem::path& capture, int step);

struct RidgeResult {
    double bestDice = 0; // best over thresholds and the tried scales
    double bestSigma = 0;
    int veinPixels = 0;
};
// A single-scale Hessian ridge detector (largest eigenvalue, dark ridges) on nir/left_0000.png,
// thresholded at the Dice-optimal level inside the true hand mask, for each of a few scales;
// the best single scale is reported (an oracle threshold: generous to the filter).
RidgeResult ridgeFilterDice(const std::filesystem::path& capture);

} // namespace vl::sim::test
