// projector_calibration.h - the projector's intrinsics, distortion and pose relative to the left
// camera, from the board corners' projector coordinates (projector_corners.h) at several poses.
//
// Zhang's method on the projector corners alone gives a start for the projector (as a camera
// that "sees" the board), each pose's board is placed by the calibrated camera, and the joint
// fit (procam_refinement.h) refines everything but the camera. Corners and poses whose error is
// far above the others' are named and left out, as for the cameras.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/calibration/calibration_types.h"
#include "pipeline/calibration/chessboard.h"
#include "pipeline/calibration/error_stats.h"
#include "pipeline/calibration/levenberg_marquardt.h"
#include "pipeline/geometry/rig.h"

namespace vl::calibration {

// One board pose seen by the (left) camera under the Gray codes.
struct ProjectorView {
    std::string name;                                         // for messages: the pose's folder
    std::vector<cv::Point2f> cameraCorners;                   // every board corner, camera pixels
    std::vector<std::optional<cv::Point2f>> projectorCorners; // the same corners in the projector
};

struct ProjectorCalibrationParams {
    DistortionModel model = DistortionModel::Standard;
    // A corner whose projector error exceeds max(cornerOutlierMinPx, cornerOutlierFactor x the
    // median corner error) is left out (a decoding error under it); a pose whose RMS exceeds
    // max(viewOutlierMinPx, viewOutlierFactor x the median pose RMS) likewise, while minViews
    // remain.
    double cornerOutlierFactor = 5.0;
    double cornerOutlierMinPx = 1.5;
    double viewOutlierFactor = 3.0;
    double viewOutlierMinPx = 1.0;
    int minViews = 3;
    // A pose needs projector coordinates for at least this share of the board's corners.
    double minCornerShare = 0.25;
    // Degenerate poses, as for a camera (camera_calibration.h).
    double minTiltSpreadDeg = 4.0;
    double maxFocalRelativeStd = 0.03;
    LmOptions lm;
};

struct ProjectorCalibration {
    geometry::CameraModel projector;
    geometry::RigidTransform leftToProjector;
    ErrorStats projectorErrors; // per used corner, projector pixels
    ErrorStats cameraErrors;    // per corner of the used poses, camera pixels
    double projectorRmsPx = 0.0;
    double initialRmsPx = 0.0;     // Zhang on the projector corners alone, before the joint fit
    cv::Vec4d projectorStd;        // standard deviations of fx, fy, cx, cy
    std::vector<ViewReport> views; // per input pose: its projector RMS, or why it was left out
    int viewsUsed = 0;
    int cornersUsed = 0;
    int cornersNotDecoded = 0; // in the used poses
    int cornersLeftOut = 0;    // outliers
    double tiltSpreadDeg = 0.0;
    LmResult lm;
};

// `camera` is the calibrated left camera; `projectorSize` the projector's resolution.
Expected<ProjectorCalibration> calibrateProjector(const geometry::CameraModel& camera,
                                                  cv::Size projectorSize, const Chessboard& board,
                                                  std::span<const ProjectorView> views,
                                                  const ProjectorCalibrationParams& params = {});

} // namespace vl::calibration
