// chessboard.h - the printed calibration target: a chessboard of inner corners and square size.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"

namespace vl::calibration {

struct Chessboard {
    int cols = 0;          // inner corners along a row (OpenCV's patternSize.width)
    int rows = 0;          // inner corners along a column
    double squareMm = 1.0; // edge of one square, millimetres (or any unit, used throughout)

    [[nodiscard]] cv::Size patternSize() const { return {cols, rows}; }
    [[nodiscard]] int cornerCount() const { return cols * rows; }
    // Corner (c, r) at (c * square, r * square, 0), row-major: the order the detector returns.
    [[nodiscard]] std::vector<cv::Point3f> objectPoints() const;
    // Distance between two neighbouring corners, in the units of squareMm.
    [[nodiscard]] double pitch() const { return squareMm; }

    // At least 3x3 inner corners (the detector needs a full quad ring) and cols != rows: a square
    // grid looks the same rotated by 90 degrees, so its corner order could not be told apart
    // between the two cameras of a pair.
    [[nodiscard]] Status validate() const;
};

} // namespace vl::calibration
