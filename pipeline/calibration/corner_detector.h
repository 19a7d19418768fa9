// corner_detector.h - chessboard inner corners in one image, refined to sub-pixel precision.
//
// The classic detector (quads, then cornerSubPix on the gradient field) is what the reference
// figures of ../shared/data/opencv_stereo were measured with; the sector-based detector
// (findChessboardCornersSB, its own sub-pixel fit) is the fallback for images the classic one
// misses (blur, uneven light).
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/calibration/chessboard.h"

namespace vl::calibration {

struct CornerDetectorParams {
    // cornerSubPix's winSize: the search window is 2 n + 1 pixels wide, so 11 is the 23 x 23
    // window of OpenCV's stereo sample and of the reference figures. It is clamped to 0.8 of the
    // smallest corner spacing in the image: a window that reaches the next corner mixes two
    // corners' gradients and pulls both.
    int subPixHalfWindow = 11;
    int subPixMaxIterations = 30;
    double subPixEpsilon = 0.01;
    // Try findChessboardCornersSB where the classic detector finds no board.
    bool sectorBasedFallback = true;
};

struct DetectedCorners {
    std::vector<cv::Point2f> corners; // row-major, Chessboard::objectPoints order
    bool sectorBased = false;         // found by the fallback detector
    double minSpacingPx = 0.0;        // smallest distance between neighbouring corners
    int subPixHalfWindow = 0;         // the refinement window used (after clamping)
};

// Finds the board in an 8-bit image (1 or 3 channels; 16-bit images are scaled to 8 bits).
// Returns nothing when the board is not found completely. The order is row-major as OpenCV
// returns it; for a board whose two corner counts sum to an even number it may start at either
// end (the board looks the same turned by 180 degrees), which calibrateStereo resolves from the
// cameras' poses. A single camera's calibration does not depend on it.
std::optional<DetectedCorners> detectChessboard(const cv::Mat& image, const Chessboard& board,
                                                const CornerDetectorParams& params = {});

// Smallest distance between neighbouring corners of a row-major grid.
double minCornerSpacing(const std::vector<cv::Point2f>& corners, const Chessboard& board);

} // namespace vl::calibration
