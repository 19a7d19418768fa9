// cross_validation.h - which lens model the views support: leave-one-view-out error.
//
// The fit's own RMS always drops when parameters are added, so it cannot say whether the
// rational model's k4..k6 describe the lens or the noise. Held-out error can: each view in turn
// is left out, the camera calibrated on the others, the left-out board's pose fitted with those
// intrinsics fixed, and its corners' reprojection error measured. A model that over-fits has a
// lower fit RMS but a higher held-out RMS.
#pragma once

#include <span>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/calibration/calibration_types.h"
#include "pipeline/calibration/chessboard.h"

namespace vl::calibration {

struct HeldOutError {
    double fitRmsPx = 0.0;     // calibration on all views
    double heldOutRmsPx = 0.0; // RMS over every view's corners when that view was left out
};

// Needs at least 4 views (each fit keeps 3).
Expected<HeldOutError> heldOutError(std::span<const BoardView> views, const Chessboard& board,
                                    cv::Size imageSize, DistortionModel model);

} // namespace vl::calibration
