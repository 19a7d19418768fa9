// camera_calibration.h - one camera from board views (Zhang's method, OpenCV's calibrateCamera),
// with per-view errors, outlier views left out and degenerate view sets refused.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/calibration/calibration_types.h"
#include "pipeline/calibration/chessboard.h"
#include "pipeline/geometry/camera_model.h"

namespace vl::calibration {

struct CameraCalibrationParams {
    DistortionModel model = DistortionModel::Standard;
    // A view whose RMS exceeds max(outlierMinPx, outlierFactor x median view RMS) is named and
    // left out, worst first and one at a time (removing one changes the others' errors), as
    // long as minViews remain. A view that bad holds a misdetected or moved board, or motion
    // blur; it would pull the whole fit.
    double outlierFactor = 3.0;
    double outlierMinPx = 1.0;
    // Then, once, a single corner whose error exceeds max(cornerOutlierMinPx, cornerOutlierFactor
    // x the fit's RMS) is left out of its view (a refinement window that reached the board's
    // edge, a reflection): on OpenCV's sample pairs, 10 of 1296 corners, which kept were up to
    // 3.9 px off their epipolar lines. An infinite outlierFactor (keep every view) keeps every
    // corner too.
    double cornerOutlierFactor = 4.0;
    double cornerOutlierMinPx = 1.0;
    int minViews = 3;
    // Degenerate view sets: boards all (nearly) parallel to each other leave the focal length
    // undetermined (Zhang 2000, section 3.3); they are refused when the normals of all boards lie
    // within this angle of each other, or when the fit's standard deviation of fx exceeds this
    // share of fx.
    double minTiltSpreadDeg = 4.0;
    double maxFocalRelativeStd = 0.03;
};

struct CameraCalibration {
    geometry::CameraModel camera;
    double rmsPx = 0.0;                           // over the used views
    std::vector<ViewReport> views;                // one per input view, input order
    std::vector<int> used;                        // indices of the used views
    std::vector<std::vector<uint8_t>> cornerMask; // per input view: 1 = corner used
    int cornersLeftOut = 0;
    std::vector<cv::Vec3d> rvecs; // board -> camera, per used view
    std::vector<cv::Vec3d> tvecs;
    cv::Vec4d intrinsicStd;     // standard deviations of fx, fy, cx, cy
    double tiltSpreadDeg = 0.0; // largest angle between two used boards' normals
};

// Calibrates from views of `board` taken by one camera. Every view must have all the board's
// corners and the same image size. Errors: fewer than params.minViews views (bad input), views
// of different sizes (names the view), degenerate poses (names the views).
Expected<CameraCalibration> calibrateCamera(std::span<const BoardView> views,
                                            const Chessboard& board, cv::Size imageSize,
                                            const CameraCalibrationParams& params = {});

// Names of views joined for a message: "a.png, b.png, c.png" (at most `limit`, then "...").
std::string joinNames(std::span<const BoardView> views, std::span<const int> indices,
                      size_t limit = 6);

} // namespace vl::calibration
