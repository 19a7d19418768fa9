// branch_spline.h - piecewise (uniform cubic B-spline) least-squares fitting of a traced
// branch, giving a smooth centreline with tangent and vein width at every output point.
//
// After Bankhead et al. 2012 (the "piecewise spline fitting" reference of the IAS paper): the
// ordered branch pixels, parameterised by chord length, are fitted by a cubic B-spline with
// knots every knotSpacing pixels (a small second-difference penalty keeps short pieces stable),
// with the branch's junction ends weighted up so that branches still meet at their nodes. The
// spline is resampled every sampleSpacing pixels. The width at each point is measured across
// the tangent on the IUWT image, where the profile falls to widthEdgeFraction of its centre
// value on each side, and is then smoothed with the same spline basis.
#pragma once

#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/segmentation/centerline_graph.h"

namespace vl::segmentation {

struct SplineSettings { // in working pixels
    float knotSpacing = 6.f;
    float sampleSpacing = 0.5f;
    float smoothness = 0.01f;
    float endWeight = 4.f; // weight of a junction end in the fit
    float widthEdgeFraction = 0.5f;
    float maxWidth = 16.f;
};

class BranchSpline {
public:
    // Sizes every buffer for frames of this working size, so that later frames of that size
    // allocate nothing whatever their content.
    void reserve(cv::Size workSize);
    // Moves each interior point across the vein (along the normal of the direction image) to
    // the peak of `ridge`, by a parabola through three samples one pixel apart: the skeleton
    // pixels are whole working pixels, the vein's centre is not. Shifts are limited to one
    // pixel; the first and last points (the nodes) stay.
    static void refineToRidge(std::span<cv::Point2f> points, const cv::Mat1f& ridge,
                              const cv::Mat1f& dirX, const cv::Mat1f& dirY);

    // Fits `pixels` (ordered; first and last are the node positions) and appends the samples
    // to graph.points, returning the branch (firstPoint/pointCount/length/meanWidth set,
    // nodes left to the caller). `fallbackWidth` is used where the profile gives no edge.
    // pinStart/pinEnd weight the ends up (junction ends).
    CenterlineBranch fit(std::span<const cv::Point2f> pixels, bool pinStart, bool pinEnd,
                         const cv::Mat1f& iuwt, const cv::Mat1b& scaleIndex,
                         std::span<const float> scaleWidth, const SplineSettings& s,
                         CenterlineGraph& graph);

private:
    // Least-squares fit of values at parameters t (0..spans) with weights; control points
    // into coef (spans + 3 of them, for each of `dims` value columns).
    void solve(std::span<const float> t, std::span<const float> weight, int spans, float lambda,
               std::span<const float> values, int dims, std::vector<float>& coef);
    // Width across the centreline; the profile's centre value goes to *centreValue.
    float widthAt(cv::Point2f p, cv::Point2f tangent, const cv::Mat1f& iuwt, float edgeFraction,
                  float maxWidth, float fallback, float* centreValue) const;

    std::vector<float> t_, weight_, values_, coef_, band_, rhs_, wt_, wv_, wcoef_;
};

} // namespace vl::segmentation
