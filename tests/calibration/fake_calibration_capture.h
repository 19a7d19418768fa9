// fake_calibration_capture.h - a small calibration capture in the spec layout (tiny grey
// images, no board in them), for tests of the reader's and the CLI's checks.
#pragma once

#include <filesystem>

namespace vl::test {

// CALIB with calib.yaml (sizes only), board.yaml (9x6, 20 mm) and `poses` pose folders, each
// with left.png, right.png (64x48) and a complete left and right Gray-code set of a 64x32
// projector.
std::filesystem::path writeFakeCalibrationCapture(const std::filesystem::path& root, int poses);

} // namespace vl::test
