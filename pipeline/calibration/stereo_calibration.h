// stereo_calibration.h - the camera pair: each camera alone (camera_calibration.h), then the
// pair with OpenCV's stereoCalibrate, then the epipolar error of the board corners.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/calibration/camera_calibration.h"
#include "pipeline/calibration/error_stats.h"
#include "pipeline/geometry/rig.h"

namespace vl::calibration {

// One pose of the board seen by both cameras; a side without a value did not find the board.
struct StereoView {
    std::optional<BoardView> left;
    std::optional<BoardView> right;
};

struct StereoCalibrationParams {
    CameraCalibrationParams camera; // for each camera alone, and the outlier rule for pairs
    // Refine the intrinsics of both cameras together with R, T (the single cameras' results are
    // the start). The joint fit uses the constraint that both see the same board: on the
    // OpenCV sample pairs it lowers the epipolar error from 0.145 to 0.131 px.
    bool refineIntrinsics = true;
    // Pairs whose relative pose (from each camera's own fit) differs from the consensus by
    // more than this are left out: a board moved between the two exposures, or a corner order
    // the cameras disagree on that no 180 degree turn explains.
    double maxPoseDisagreementDeg = 5.0;
};

struct StereoCalibration {
    CameraCalibration left; // each camera alone (its RMS is the "rms_left" figure)
    CameraCalibration right;
    geometry::Rig rig;             // the cameras after the joint fit, and left -> right
    double rmsPx = 0.0;            // the joint fit's RMS over both cameras' points
    std::vector<ViewReport> pairs; // one per input view: the pair's RMS, or why it was not used
    int pairsUsed = 0;
    ErrorStats epipolar;    // of the corners of the used pairs, pixels
    int reorderedPairs = 0; // pairs whose right corner order was turned by 180 degrees
};

// Errors name the views. The cameras' sizes are those of their images.
Expected<StereoCalibration> calibrateStereo(std::span<const StereoView> views,
                                            const Chessboard& board, cv::Size leftSize,
                                            cv::Size rightSize,
                                            const StereoCalibrationParams& params = {});

// Pair calibration with both cameras' intrinsics given and kept: only R and T are fitted.
struct StereoExtrinsics {
    geometry::RigidTransform leftToRight;
    double rmsPx = 0.0;
    std::vector<ViewReport> pairs;
    int pairsUsed = 0;
    ErrorStats epipolar;
};
Expected<StereoExtrinsics> calibrateStereoExtrinsics(std::span<const StereoView> views,
                                                     const Chessboard& board,
                                                     const geometry::CameraModel& left,
                                                     const geometry::CameraModel& right,
                                                     const StereoCalibrationParams& params = {});

} // namespace vl::calibration
