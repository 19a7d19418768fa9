// synthetic_views.h - board corners projected through known cameras, for tests with an exact
// truth (no images: the corner detector is tested on real and rendered images elsewhere).
#pragma once

#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/calibration/calibration_types.h"
#include "pipeline/calibration/chessboard.h"
#include "pipeline/geometry/rig.h"

namespace vl::test {

// A camera with focal length f, the principal point near the centre and mild distortion.
geometry::CameraModel syntheticCamera(cv::Size size, double f, std::vector<double> dist = {});

// `count` board poses (board -> camera) in front of `cam`: the board's centre at `distanceMm`
// (+- 15 %), tilted by up to `maxTiltDeg` about random in-plane axes, turned in-plane by up to
// 20 degrees, and every corner inside the image with a margin of 20 px.
std::vector<geometry::RigidTransform> boardPoses(const geometry::CameraModel& cam,
                                                 const calibration::Chessboard& board,
                                                 double distanceMm, double maxTiltDeg, int count,
                                                 std::mt19937& rng);

// The corners of `board` at `pose` as `cam` sees them, plus Gaussian noise of `sigmaPx`.
calibration::BoardView projectBoard(const geometry::CameraModel& cam,
                                    const geometry::RigidTransform& pose,
                                    const calibration::Chessboard& board, double sigmaPx,
                                    std::mt19937& rng, std::string name);

// Angle of the rotation a * b^T, degrees.
double rotationErrorDeg(const cv::Matx33d& a, const cv::Matx33d& b);

} // namespace vl::test
