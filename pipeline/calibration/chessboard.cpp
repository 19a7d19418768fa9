// chessboard.cpp
#include "pipeline/calibration/chessboard.h"

#include <cmath>
#include <string>

namespace vl::calibration {

std::vector<cv::Point3f> Chessboard::objectPoints() const {
    std::vector<cv::Point3f> points;
    points.reserve(static_cast<size_t>(std::max(0, cornerCount())));
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            points.emplace_back(static_cast<float>(c * squareMm), static_cast<float>(r * squareMm),
                                0.0f);
    return points;
}

Status Chessboard::validate() const {
    const std::string what = "board " + std::to_string(cols) + "x" + std::to_string(rows) + ": ";
    if (cols < 3 || rows < 3)
        return Error::badInput(what + "needs at least 3x3 inner corners");
    if (cols > 200 || rows > 200)
        return Error::badInput(what + "more than 200 inner corners along a side");
    if (cols == rows)
        return Error::badInput(what + "a square grid of corners is ambiguous under a 90 degree "
                                      "rotation; use a board with different column and row counts");
    if (!(squareMm > 0.0) || !std::isfinite(squareMm))
        return Error::badInput(what + "square size must be a positive number");
    return {};
}

} // namespace vl::calibration
