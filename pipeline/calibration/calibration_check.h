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

// Which statistic of a measure's per-point errors its limit applies to. The RMS is the
// calibration's own figure, right for a flat target; a hand's silhouette, hairs and knuckles
// give a few wild points on every scan, which the median ignores while a moved camera or
// projector, which shifts every point alike, still shows in it in full.
enum class CheckStatistic { Rms, Median };

struct CalibrationCheckParams {
    int gridStepPx = 8;        // spacing of the projector grid points
    int pixelStride = 1;       // camera pixels read: every n-th of every n-th row (speed)
    int minSamples = 12;       // decoded camera pixels needed around a grid point
    double fitOutlierPx = 1.5; // camera pixels: samples off the local fit by more are dropped
    // Limits (on `statistic`) beyond which the calibration does not hold.
    CheckStatistic statistic = CheckStatistic::Rms;
    double maxEpipolarPx = 0.5;              // left <-> right, camera pixels
    double maxProjectorEpipolarPx = 1.0;     // left <-> projector, mean of camera/projector pixels
    double maxProjectorReprojectionPx = 1.0; // stereo points into the projector, projector px
    double maxPlaneRmsMm = 0.3;              // flatness, when the scene is a plane
    // The scene counts as a plane when this share of the points lies within planeInlierMm.
    double planeInlierMm = 1.0;
    double minPlaneShare = 0.9;
};

// What a measure measures; its name and unit follow from it.
enum class CheckMeasureKind {
    EpipolarLeftRight,     // camera pixels
    EpipolarLeftProjector, // mean of camera and projector pixels
    ProjectorReprojection, // the stereo points in the projector, projector pixels
    PlaneFlatness,         // the scanned plane's RMS, mm
};
[[nodiscard]] const char* measureName(CheckMeasureKind kind); // "epipolar left-right", ...
[[nodiscard]] const char* measureUnit(CheckMeasureKind kind); // "px" or "mm"

struct CheckMeasure {
    CheckMeasureKind kind = CheckMeasureKind::EpipolarLeftRight;
    ErrorStats stats;
    double limit = 0; // on value()
    CheckStatistic statistic = CheckStatistic::Rms;
    [[nodiscard]] const char* name() const { return measureName(kind); }
    [[nodiscard]] const char* unit() const { return measureUnit(kind); }
    [[nodiscard]] double value() const {
        return statistic == CheckStatistic::Median ? stats.median : stats.rms;
    }
    [[nodiscard]] bool holds() const { return value() <= limit; }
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
    // One line for a log: the measures with their limits ("epipolar left-right median 0.012 px
    // (limit 1.000), ...").
    [[nodiscard]] std::string summary() const;
    // The reasons in one line, "; " between them.
    [[nodiscard]] std::string reasonsLine() const;
};

// The settings of the check made on every skin scan (the daemon, `veinlight process`): limits
// on the medians, px (left-right epipolar; projector epipolar and reprojection), and a quarter
// of the pixels into a quarter of the grid points (still ~80 samples a point; 4x faster): a
// camera or projector that moved shifts every point alike, so the medians lose nothing.
CalibrationCheckParams perScanCheckParams(double maxEpipolarPx = 1.0, double maxProjectorPx = 1.5);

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
