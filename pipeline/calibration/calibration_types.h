// calibration_types.h - what the calibration stages exchange: board observations, the lens
// model to fit, and the per-view report the engineer reads.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

namespace vl::calibration {

// The lens distortion fitted. Standard: k1 k2 p1 p2 k3 (5 coefficients). Rational: the IAS
// paper's 8 (k1..k6, p1, p2; Eq. 2), which needs many well-spread views to be determined.
enum class DistortionModel { Standard, Rational };

[[nodiscard]] const char* modelName(DistortionModel model);
[[nodiscard]] std::optional<DistortionModel> parseModel(std::string_view name);
// calibrateCamera / stereoCalibrate flags for the model.
[[nodiscard]] int modelFlags(DistortionModel model);

// The board's corners seen in one image; `name` (the image's file) is what messages cite.
struct BoardView {
    std::string name;
    std::vector<cv::Point2f> corners; // Chessboard::objectPoints order
    cv::Size imageSize;               // of the image the corners were found in
};

// How one view (image, or stereo pair, or projector pose) fared in a calibration.
struct ViewReport {
    std::string name;
    double rmsPx = 0.0; // RMS reprojection error of the view in the final fit (or when left out)
    bool used = true;   // false: left out (outlier, inconsistent, or board not found)
    std::string note;   // why it was left out, or what was done to it
};

} // namespace vl::calibration
