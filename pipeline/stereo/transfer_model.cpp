// transfer_model.cpp - see transfer_model.h.
#include "pipeline/stereo/transfer_model.h"

#include <algorithm>
#include <cmath>

namespace vl::stereo {

namespace {

// The polynomial terms of a point for a disparity surface.
void terms(cv::Point2d p, double t[6]) {
    const double x = p.x / TransferModel::kScale, y = p.y / TransferModel::kScale;
    t[0] = 1;
    t[1] = x;
    t[2] = y;
    t[3] = x * x;
    t[4] = x * y;
    t[5] = y * y;
}

int termCount(int degree) {
    return degree <= 0 ? 1 : (degree == 1 ? 3 : 6);
}

// Solves the n x n symmetric positive system A x = b (n <= 6) by Cholesky; false if singular.
bool solveSpd(double A[6][6], double b[6], int n, double x[6]) {
    double L[6][6] = {};
    for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
            double s = A[i][j];
            for (int k = 0; k < j; ++k)
                s -= L[i][k] * L[j][k];
            if (i == j) {
                if (!(s > 1e-12 * (std::abs(A[i][i]) + 1e-300)))
                    return false;
                L[i][i] = std::sqrt(s);
            } else {
                L[i][j] = s / L[j][j];
            }
        }
    double y[6];
    for (int i = 0; i < n; ++i) {
        double s = b[i];
        for (int k = 0; k < i; ++k)
            s -= L[i][k] * y[k];
        y[i] = s / L[i][i];
    }
    for (int i = n - 1; i >= 0; --i) {
        double s = y[i];
        for (int k = i + 1; k < n; ++k)
            s -= L[k][i] * x[k];
        x[i] = s / L[i][i];
    }
    return true;
}

} // namespace

TransferModel TransferModel::homography(const cv::Matx33d& H) {
    TransferModel m;
    m.H_ = H;
    m.isHomography_ = true;
    m.valid_ = std::abs(cv::determinant(H)) > 1e-12;
    return m;
}

TransferModel TransferModel::disparity(std::span<const double> c) {
    TransferModel m;
    if (c.size() != 1 && c.size() != 3 && c.size() != 6)
        return m;
    std::copy(c.begin(), c.end(), m.c_.begin());
    m.degree_ = c.size() == 1 ? 0 : (c.size() == 3 ? 1 : 2);
    m.valid_ = true;
    return m;
}

TransferModel TransferModel::plane(const cv::Vec3d& n, double c, double focal, double baseline) {
    // d(x, y) = f B / Z with Z = c / (n . (x / f, y / f, 1)): affine in x and y.
    const double k = baseline / c;
    const double coef[3] = {k * n[2] * focal, k * n[0] * kScale, k * n[1] * kScale};
    return disparity(coef);
}

TransferModel TransferModel::shifted(double delta) const {
    TransferModel m = *this;
    if (isHomography_)
        m.H_ = cv::Matx33d(1, 0, -delta, 0, 1, 0, 0, 0, 1) * H_;
    else
        m.c_[0] += delta;
    return m;
}

double TransferModel::disparityAt(cv::Point2d p) const {
    if (isHomography_)
        return p.x - map(p).x;
    double t[6];
    terms(p, t);
    double d = 0;
    for (int i = 0; i < termCount(degree_); ++i)
        d += c_[static_cast<size_t>(i)] * t[i];
    return d;
}

cv::Point2d TransferModel::map(cv::Point2d p) const {
    if (isHomography_) {
        const cv::Vec3d q = H_ * cv::Vec3d(p.x, p.y, 1.0);
        return {q[0] / q[2], q[1] / q[2]};
    }
    return {p.x - disparityAt(p), p.y};
}

cv::Point2d TransferModel::mapDirection(cv::Point2d p, cv::Point2d v) const {
    // Central difference over a pixel: exact for the affine forms, ample for the others.
    const cv::Point2d a = map(p - 0.5 * v), b = map(p + 0.5 * v);
    const cv::Point2d d = b - a;
    const double n = std::hypot(d.x, d.y);
    return n > 1e-12 ? d * (1.0 / n) : v;
}

TransferModel fitDisparitySurface(std::span<const cv::Point2d> points,
                                  std::span<const double> disparities, int degree, int iterations,
                                  std::span<double> weights, double* residualSigma) {
    const int n = termCount(degree);
    const size_t count = std::min(points.size(), disparities.size());
    if (count < static_cast<size_t>(3 * n) || weights.size() < count)
        return {};
    std::fill(weights.begin(), weights.begin() + static_cast<long>(count), 1.0);
    double coef[6] = {};
    double sigma = 0;
    bool solved = false;
    for (int it = 0; it <= std::max(0, iterations); ++it) {
        double A[6][6] = {}, b[6] = {};
        double t[6];
        double wsum = 0;
        for (size_t i = 0; i < count; ++i) {
            const double w = weights[i];
            if (w <= 0)
                continue;
            wsum += w;
            terms(points[i], t);
            for (int r = 0; r < n; ++r) {
                b[r] += w * t[r] * disparities[i];
                for (int c = 0; c <= r; ++c)
                    A[r][c] += w * t[r] * t[c];
            }
        }
        if (wsum < 3 * n)
            break;
        for (int r = 0; r < n; ++r)
            for (int c = r + 1; c < n; ++c)
                A[r][c] = A[c][r];
        double x[6] = {};
        if (!solveSpd(A, b, n, x))
            break;
        std::copy(x, x + 6, coef);
        solved = true;
        // Residuals into `weights` (the caller's buffer doubles as scratch), their median
        // absolute value gives a robust spread, then Tukey's biweight from it.
        const auto residualAt = [&](size_t i) {
            terms(points[i], t);
            double d = 0;
            for (int r = 0; r < n; ++r)
                d += x[r] * t[r];
            return disparities[i] - d;
        };
        for (size_t i = 0; i < count; ++i)
            weights[i] = std::abs(residualAt(i));
        const auto mid = weights.begin() + static_cast<long>(count / 2);
        std::nth_element(weights.begin(), mid, weights.begin() + static_cast<long>(count));
        sigma = 1.4826 * *mid;
        const double cut = 4.685 * std::max(sigma, 0.25);
        for (size_t i = 0; i < count; ++i) {
            const double u = residualAt(i) / cut;
            weights[i] = std::abs(u) < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
        }
        if (it == iterations)
            break;
    }
    if (!solved)
        return {};
    if (residualSigma)
        *residualSigma = sigma;
    return TransferModel::disparity(std::span<const double>(coef, static_cast<size_t>(n)));
}

} // namespace vl::stereo
