// smoothing_spline.cpp - see smoothing_spline.h.
#include "pipeline/stereo/smoothing_spline.h"

#include <algorithm>
#include <cmath>

namespace vl::stereo {

namespace {

// Uniform cubic B-spline basis at local parameter u in [0, 1], and its derivative.
void basis(double u, double b[4], double d[4]) {
    const double v = 1 - u, u2 = u * u, u3 = u2 * u;
    b[0] = v * v * v / 6;
    b[1] = (3 * u3 - 6 * u2 + 4) / 6;
    b[2] = (-3 * u3 + 3 * u2 + 3 * u + 1) / 6;
    b[3] = u3 / 6;
    if (d) {
        d[0] = -v * v / 2;
        d[1] = (3 * u2 - 4 * u) / 2;
        d[2] = (-3 * u2 + 2 * u + 1) / 2;
        d[3] = u2 / 2;
    }
}

} // namespace

bool SmoothingSpline::fit(std::span<const double> t, std::span<const double> values, int dims,
                          std::span<const double> weights, double t0, double t1, int spans,
                          double lambda) {
    if (dims < 1 || dims > kMaxDims || spans < 1 || !(t1 > t0) ||
        values.size() < t.size() * static_cast<size_t>(dims) || weights.size() < t.size())
        return false;
    dims_ = dims;
    spans_ = spans;
    controls_ = spans + 3;
    t0_ = t0;
    t1_ = t1;
    scale_ = spans / (t1 - t0);
    const size_t n = static_cast<size_t>(controls_);
    band_.assign(n * 4, 0.0); // band_[i * 4 + k] = A(i, i + k)
    lower_.assign(n * 4, 0.0);
    rhs_.assign(n * static_cast<size_t>(dims), 0.0);
    coef_.assign(n * static_cast<size_t>(dims), 0.0);
    double wsum = 0;
    for (size_t i = 0; i < t.size(); ++i) {
        const double w = weights[i];
        if (!(w > 0))
            continue;
        wsum += w;
        const double u = std::clamp((t[i] - t0) * scale_, 0.0, static_cast<double>(spans));
        const int k = std::min(static_cast<int>(u), spans - 1);
        double b[4];
        basis(u - k, b, nullptr);
        for (int a = 0; a < 4; ++a) {
            const size_t row = static_cast<size_t>(k + a);
            for (int c = a; c < 4; ++c)
                band_[row * 4 + static_cast<size_t>(c - a)] += w * b[a] * b[c];
            for (int d = 0; d < dims; ++d)
                rhs_[row * static_cast<size_t>(dims) + static_cast<size_t>(d)] +=
                    w * b[a] * values[i * static_cast<size_t>(dims) + static_cast<size_t>(d)];
        }
    }
    if (!(wsum > 0))
        return false;
    // Second-difference penalty: D^T D with rows (1, -2, 1).
    const double l = std::max(0.0, lambda) * wsum / static_cast<double>(n) + 1e-9 * wsum;
    for (size_t k = 1; k + 1 < n; ++k) {
        const size_t idx[3] = {k - 1, k, k + 1};
        const double coef[3] = {1, -2, 1};
        for (int a = 0; a < 3; ++a)
            for (int c = a; c < 3; ++c)
                band_[idx[a] * 4 + static_cast<size_t>(c - a)] += l * coef[a] * coef[c];
    }
    // Banded Cholesky: lower_[i * 4 + k] = L(i, i - k).
    for (size_t i = 0; i < n; ++i) {
        const size_t j0 = i >= 3 ? i - 3 : 0;
        for (size_t j = j0; j <= i; ++j) {
            double s = band_[j * 4 + (i - j)]; // A(j, i) = A(i, j)
            for (size_t k = std::max(j0, j >= 3 ? j - 3 : 0); k < j; ++k)
                s -= lower_[i * 4 + (i - k)] * lower_[j * 4 + (j - k)];
            if (i == j) {
                if (!(s > 0))
                    return false;
                lower_[i * 4] = std::sqrt(s);
            } else {
                lower_[i * 4 + (i - j)] = s / lower_[j * 4];
            }
        }
    }
    // Forward and back substitution for each column.
    const size_t D = static_cast<size_t>(dims);
    for (size_t d = 0; d < D; ++d) {
        for (size_t i = 0; i < n; ++i) {
            double s = rhs_[i * D + d];
            for (size_t k = i >= 3 ? i - 3 : 0; k < i; ++k)
                s -= lower_[i * 4 + (i - k)] * coef_[k * D + d];
            coef_[i * D + d] = s / lower_[i * 4];
        }
        for (size_t i = n; i-- > 0;) {
            double s = coef_[i * D + d];
            for (size_t k = i + 1; k < std::min(n, i + 4); ++k)
                s -= lower_[k * 4 + (k - i)] * coef_[k * D + d];
            coef_[i * D + d] = s / lower_[i * 4];
        }
    }
    return true;
}

void SmoothingSpline::evaluate(double t, double* value, double* derivative) const {
    const double u = std::clamp((t - t0_) * scale_, 0.0, static_cast<double>(spans_));
    const int k = std::min(static_cast<int>(u), spans_ - 1);
    double b[4], db[4];
    basis(u - k, b, db);
    const size_t D = static_cast<size_t>(dims_);
    for (size_t d = 0; d < D; ++d) {
        double v = 0, g = 0;
        for (int a = 0; a < 4; ++a) {
            const double c = coef_[static_cast<size_t>(k + a) * D + d];
            v += b[a] * c;
            g += db[a] * c;
        }
        value[d] = v;
        if (derivative)
            derivative[d] = g * scale_;
    }
}

} // namespace vl::stereo
