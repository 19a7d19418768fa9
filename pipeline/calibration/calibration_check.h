// calibration_check.h - does a calibration still hold? Measured on a fresh Gray-code scan
// (for the engineer after the device was moved, knocked or shipped).
//
// Matches: a grid of projector pixels, each located in the left (and right) camera image to
// sub-pixel precision by a local affine fit of the decoded projector coordinates around it.
// From them:
//  - the epipolar error left <-> right: the cameras' relative pose and intrinsics;
//  - the epipolar error left <-> projector: the projector's pose and intrinsics, as far as the
//    epipolar geometry sees them;
//  - the projector reprojection error of the points triangulated by the two cameras: what the
//    epipolar error cannot see (a projector shifted along its epipolar lines), and exactly what
//    the clinician would see as an overlay off the vein;
//  - when the scene is a plane (a flat target under the device): its flatness after
//    triangulation, which bent geometry (wrong distortion) spoils.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/calibration/error_stats.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/structured_light/decoded_view.h"

namespace vl::calibration {

struct CalibrationCheckParams {
    int gridStepPx = 8;        // spacing of the projector grid points
    int minSamples = 12;       // decoded camera pixels needed around a grid point
    double fitOutlierPx = 1.5; // camera pixels: samples off the local fit by more are dropped
    // Limits (RMS) beyond which the calibration does not hold.
    double maxEpipolarPx = 0.5;              // left <-> right, camera pixels
    double maxProjectorEpipolarPx = 1.0;     // left <-> projector, mean of camera/projector pixels
    double maxProjectorReprojectionPx = 1.0; // stereo points into the projector, projector px
    double maxPlaneRmsMm = 0.3;              // flatness, when the scene is a plane
    // The scene counts as a plane when this share of the points lies within planeInlierMm.
    double planeInlierMm = 1.0;
    double minPlaneShare = 0.9;
};

struct CheckMeasure {
    std::string name; // "epipolar left-right", ...
    ErrorStats stats;
    double limit = 0; // on stats.rms
    std::string unit; // "px" or "mm"
    [[nodiscard]] bool holds() const { return stats.rms <= limit; }
};

struct CalibrationCheck {
    int gridPoints = 0;    // projector grid points tried
    int leftMatches = 0;   // found in the left camera
    int stereoMatches = 0; // found in both cameras
    std::vector<CheckMeasure> measures;
    bool sceneIsPlane = false;
    double planeShare = 0; // share of the points within planeInlierMm of the best plane
    bool holds = false;
    std::vector<std::string> reasons; // why it does not hold
};

// `right` may be empty (no right Gray-code set). The rig must have the projector.
Expected<CalibrationCheck> checkCalibration(const geometry::Rig& rig,
                                            const structured_light::DecodedView& left,
                                            const structured_light::DecodedView& right,
                                            const CalibrationCheckParams& params = {});

// Sub-pixel camera positions of projector grid points (x = k * step, y = l * step), from the
// decoded view; nothing where too few pixels decode around it.
std::vector<std::optional<cv::Point2f>>
locateProjectorGrid(const structured_light::DecodedView& view, cv::Size projectorSize,
                    const CalibrationCheckParams& params, std::vector<cv::Point2f>& gridPoints);

} // namespace vl::calibration
