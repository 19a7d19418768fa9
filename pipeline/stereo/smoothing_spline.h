// smoothing_spline.h - a uniform cubic B-spline fitted by penalised least squares: the
// "piecewise polynomial with cubic splines inside segments" of the IAS paper's centreline
// fitting, for any number of value columns (x y z, or a radius).
//
// The parameter range [t0, t1] is divided into `spans` equal segments; the curve is one cubic
// per segment with continuous first and second derivatives at the joins. The control points
// minimise  sum_i w_i |v_i - C(t_i)|^2 + lambda * W * sum_k |c_(k-1) - 2 c_k + c_(k+1)|^2
// (W = the mean weight per control point, so that lambda does not depend on the point count),
// solved as a banded system (half-bandwidth 3) by Cholesky. Buffers are reused: fitting the
// same or fewer control points again allocates nothing.
#pragma once

#include <span>
#include <vector>

namespace vl::stereo {

class SmoothingSpline {
public:
    static constexpr int kMaxDims = 4;

    // values: row-major, `dims` per point. False when the system is singular (no data).
    bool fit(std::span<const double> t, std::span<const double> values, int dims,
             std::span<const double> weights, double t0, double t1, int spans, double lambda);

    // value (dims entries) and, when not null, the derivative d/dt at t (clamped to the range).
    void evaluate(double t, double* value, double* derivative = nullptr) const;

    [[nodiscard]] int dims() const { return dims_; }
    [[nodiscard]] double t0() const { return t0_; }
    [[nodiscard]] double t1() const { return t1_; }

private:
    std::vector<double> band_, lower_, rhs_, coef_;
    double t0_ = 0, t1_ = 1, scale_ = 1;
    int spans_ = 1, dims_ = 1, controls_ = 4;
};

} // namespace vl::stereo
