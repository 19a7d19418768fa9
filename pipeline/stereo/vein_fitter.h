// vein_fitter.h - one 3D vein from the triangulated points of a matched run: the centreline as
// a smoothing cubic spline (IAS paper: "the vein centerline is divided into equal segments, the
// polynomial fitting is implemented between different segments, three-spline interpolation in
// each segment"), robust to the odd mismatched point, resampled evenly in 3D; and the radius
// from the vein's width in both views, fitted the same way with longer segments.
//
// The parameter is the arc length along the left centreline (smooth and monotonic, unlike the
// chord length of noisy 3D points). Reused buffers: no allocation per frame in steady state.
#pragma once

#include <span>
#include <vector>

#include "pipeline/stereo/centerline_matcher.h"
#include "pipeline/stereo/smoothing_spline.h"
#include "pipeline/stereo/stereo_geometry.h"
#include "pipeline/stereo/stereo_params.h"
#include "pipeline/stereo/vein_set.h"

namespace vl::stereo {

class VeinFitter {
public:
    VeinFitter(const StereoGeometry& geometry, const FitParams& params = {});

    void setParams(const FitParams& params) { params_ = params; }

    // Fits the run's matches (in order along the left branch) with their triangulated points
    // (`valid[i]` = 0 where triangulation failed) and appends one vein (samples without depth)
    // to `out`. `fitted[i]` receives the fitted centreline at match i's parameter and
    // `inlier[i]` whether the robust fit kept it. False (nothing appended) when the run is too
    // short or degenerate.
    bool fit(std::span<const PointMatch> matches, std::span<const cv::Vec3d> points,
             std::span<const uint8_t> valid, VeinSet& out, std::span<cv::Vec3d> fitted,
             std::span<uint8_t> inlier);

private:
    [[nodiscard]] double robustSigma(std::span<const double> residuals, size_t count);

    const StereoGeometry* geometry_;
    FitParams params_;
    SmoothingSpline curve_, radius_;
    std::vector<double> t_, xyz_, w_, base_, res_, scratch_, rt_, rv_, rw_;
};

} // namespace vl::stereo
