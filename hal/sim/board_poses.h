// board_poses.h - where the calibration board is held for each pose of a calibration capture.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "hal/sim/scene.h"
#include "hal/sim/sim_random.h"
#include "pipeline/geometry/rig.h"

namespace vl::sim {

struct BoardPose {
    geometry::RigidTransform boardToWorld;
    std::vector<cv::Point2d> left, right, projector; // true inner-corner pixels, row by row
};

// The inner corners of `board` in the board frame, row by row (OpenCV's order).
std::vector<cv::Vec3d> boardCorners(const ChessBoard& board);

// `count` poses: the first nearly frontal, the others tilted 10-40 degrees about random axes,
// 300-420 mm away, every corner inside both cameras and the projector's image with a margin.
std::vector<BoardPose> generateBoardPoses(const Scene& scene, int count, SimRandom& rng);

} // namespace vl::sim
