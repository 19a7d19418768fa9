// procam_refinement.h - the joint fit of the projector through the calibrated camera.
//
// Unknowns: the projector's intrinsics and distortion, the pose camera -> projector, and every
// board pose (board -> camera). Residuals: the reprojection errors of the board corners in the
// camera (whose intrinsics stay fixed: they come from many more views) and of the decoded
// corners in the projector. This is stereo calibration with one side's intrinsics fixed and the
// other's refined, which OpenCV's stereoCalibrate cannot express (its flags fix both or
// neither); the camera's residuals are what pins each board pose, so the projector is
// calibrated "through" the camera as the IAS paper (section 2.2) and Moreno & Taubin do.
#pragma once

#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/calibration/calibration_types.h"
#include "pipeline/calibration/levenberg_marquardt.h"
#include "pipeline/geometry/rig.h"

namespace vl::calibration {

// One board pose.
struct ProcamPose {
    std::vector<cv::Point3f> object;        // the board's corners
    std::vector<cv::Point2f> camera;        // all of them, seen by the camera
    std::vector<int> projectorIndex;        // corners with a projector coordinate (into object)
    std::vector<cv::Point2f> projector;     // their projector coordinates
    geometry::RigidTransform boardToCamera; // start, and the fit's result
};

struct ProcamFit {
    geometry::CameraModel projector; // start, and result (size kept)
    geometry::RigidTransform cameraToProjector;
    LmResult lm;
    // Standard deviations of fx, fy, cx, cy from the fit's covariance, sigma^2 (J^T J)^-1 with
    // sigma^2 the residual variance: how well the poses determine the projector.
    cv::Vec4d projectorStd;
};

// Refines `fit` and the poses' boardToCamera in place. The projector's distortion keeps its
// length (5 or 8 coefficients).
void refineProcam(const geometry::CameraModel& camera, ProcamFit& fit, std::span<ProcamPose> poses,
                  const LmOptions& options = {});

// Reprojection error (pixels) of every projector corner of a pose, and of every camera corner.
std::vector<double> projectorErrors(const ProcamFit& fit, const ProcamPose& pose);
std::vector<double> cameraErrors(const geometry::CameraModel& camera, const ProcamPose& pose);

} // namespace vl::calibration
