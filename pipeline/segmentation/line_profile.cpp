// line_profile.cpp - see line_profile.h.
#include "pipeline/segmentation/line_profile.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace vl::segmentation {
namespace {

constexpr int kMaxReach = 32;

// Bilinear sample of a point inside the image (to within rounding: the cell is clamped, so it
// never reads outside).
template <typename T>
float sampleInside(const cv::Mat& img, float x, float y) {
    const int x0 = std::min(static_cast<int>(x), img.cols - 2);
    const int y0 = std::min(static_cast<int>(y), img.rows - 2);
    const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
    const T* r0 = img.ptr<T>(y0) + x0;
    const T* r1 = img.ptr<T>(y0 + 1) + x0;
    const float a = static_cast<float>(r0[0]), b = static_cast<float>(r0[1]);
    const float c = static_cast<float>(r1[0]), d = static_cast<float>(r1[1]);
    return (a + fx * (b - a)) + fy * ((c + fx * (d - c)) - (a + fx * (b - a)));
}

bool insideImage(const cv::Mat& img, cv::Point2f q) {
    return q.x >= 0.f && q.y >= 0.f && q.x <= static_cast<float>(img.cols - 1) &&
           q.y <= static_cast<float>(img.rows - 1);
}

// The profile across the line, summed along it; false when a sample falls outside the image.
template <typename T>
bool readProfile(const cv::Mat& img, cv::Point2f c, cv::Point2f n, const LineProfileSettings& s,
                 int reach, std::array<float, 2 * kMaxReach + 1>& prof) {
    if (img.cols < 2 || img.rows < 2)
        return false;
    const cv::Point2f t(n.y, -n.x); // along the line
    const float sign = s.dark ? 1.f : -1.f;
    // The samples span a parallelogram; when its corners are inside the image, so is every
    // sample (the common case: no test per sample). Should rounding put an interior sample a
    // hair outside, sampleInside still reads inside.
    bool corners = true;
    for (const int i : {-reach, reach})
        for (const int j : {-s.alongHalf, s.alongHalf})
            corners = corners &&
                      insideImage(img, c + static_cast<float>(i) * n + static_cast<float>(j) * t);
    for (int i = -reach; i <= reach; ++i) {
        float sum = 0.f;
        for (int j = -s.alongHalf; j <= s.alongHalf; ++j) {
            const cv::Point2f q = c + static_cast<float>(i) * n + static_cast<float>(j) * t;
            if (!corners && !insideImage(img, q))
                return false;
            sum += sampleInside<T>(img, q.x, q.y);
        }
        prof[static_cast<size_t>(i + reach)] = sign * sum; // dark line = a minimum
    }
    return true;
}

bool readAnyProfile(const cv::Mat& image, cv::Point2f centre, cv::Point2f normal,
                    const LineProfileSettings& s, int reach,
                    std::array<float, 2 * kMaxReach + 1>& prof) {
    switch (image.depth()) {
    case CV_8U:
        return readProfile<uint8_t>(image, centre, normal, s, reach, prof);
    case CV_16U:
        return readProfile<uint16_t>(image, centre, normal, s, reach, prof);
    case CV_32F:
        return readProfile<float>(image, centre, normal, s, reach, prof);
    default:
        return false;
    }
}

// Solves the symmetric positive-definite 3x3 system A x = b by Cholesky, written out: this
// runs 25 times per fitted centreline point, where cv::solve's generic path (Mat headers, a
// dispatch per call) cost more than the arithmetic. False when A is not positive definite.
bool solveSpd3(const cv::Matx33d& A, const cv::Vec3d& b, cv::Vec3d& x) {
    const double l00 = A(0, 0);
    if (!(l00 > 0))
        return false;
    const double r0 = std::sqrt(l00);
    const double l10 = A(1, 0) / r0, l20 = A(2, 0) / r0;
    const double d1 = A(1, 1) - l10 * l10;
    if (!(d1 > 0))
        return false;
    const double r1 = std::sqrt(d1);
    const double l21 = (A(2, 1) - l20 * l10) / r1;
    const double d2 = A(2, 2) - l20 * l20 - l21 * l21;
    if (!(d2 > 0))
        return false;
    const double r2 = std::sqrt(d2);
    // L y = b, then L^T x = y.
    const double y0 = b[0] / r0;
    const double y1 = (b[1] - l10 * y0) / r1;
    const double y2 = (b[2] - l20 * y0 - l21 * y1) / r2;
    x[2] = y2 / r2;
    x[1] = (y1 - l21 * x[2]) / r1;
    x[0] = (y0 - l10 * x[1] - l20 * x[2]) / r0;
    return true;
}

} // namespace

float lineHalfWidth(const cv::Mat& image, cv::Point2f centre, cv::Point2f normal,
                    const LineProfileSettings& s) {
    const int reach = std::clamp(s.reach, 2, kMaxReach);
    const int slack = std::clamp(s.centreSlack, 0, reach - 1);
    std::array<float, 2 * kMaxReach + 1> prof{};
    if (!readAnyProfile(image, centre, normal, s, reach, prof))
        return -1.f;
    const auto at = [&](int i) { return prof[static_cast<size_t>(i + reach)]; };
    int m = 0;
    for (int i = -slack; i <= slack; ++i)
        if (at(i) < at(m))
            m = i;
    // The surroundings: the brighter of the two ends. A dark band on one side (another vein,
    // the hand's rim) then makes the line look wider, never sharper: a vein is not lost to it.
    const float level =
        std::max(0.5f * (at(-reach) + at(-reach + 1)), 0.5f * (at(reach) + at(reach - 1)));
    const float depth = level - at(m);
    if (!(depth > 0.f))
        return -1.f;
    const float half = at(m) + 0.5f * depth;
    const auto recovery = [&](int step) {
        for (int i = m + step; i >= -reach && i <= reach; i += step)
            if (at(i) >= half) { // crossed between i - step and i: interpolate
                const float a = at(i - step), b = at(i);
                const float frac = b > a ? (half - a) / (b - a) : 1.f;
                return static_cast<float>(std::abs(i - m)) - 1.f + frac;
            }
        return static_cast<float>(reach);
    };
    return 0.5f * (recovery(-1) + recovery(+1));
}

bool fitLineCentre(const cv::Mat& image, cv::Point2f centre, cv::Point2f normal, float sigma,
                   const LineCentreSettings& s, float& shift) {
    const int reach = std::clamp(s.reach, 4, kMaxReach);
    LineProfileSettings ps;
    ps.alongHalf = s.alongHalf;
    ps.dark = s.dark;
    std::array<float, 2 * kMaxReach + 1> prof{};
    if (!readAnyProfile(image, centre, normal, ps, reach, prof))
        return false;
    // v(t) = a + b t + c g(t - t0): the line as a Gaussian of the vein's blur on a linear
    // background. The background's slope is what moves a plain minimum off the centre (the
    // LED falloff, a tendon's shading beside the vein); fitted with it, t0 is not biased.
    // For each t0 on a grid the fit is linear in (a, b, c); the best t0 is then refined by a
    // parabola through the residuals of its neighbours.
    // The grid steps by half a pixel, so t - t0 is a multiple of half a pixel: the Gaussian
    // comes from a table of 4 (reach + maxShift) + 1 values instead of one exp per term.
    constexpr int kMaxSteps = 2 * 16;
    const int steps = std::clamp(static_cast<int>(std::floor(2.f * s.maxShift)), 1, kMaxSteps);
    std::array<double, 2 * (2 * kMaxReach + kMaxSteps) + 1> gauss{};
    const int half = 2 * reach + steps;                                     // |2 (t - t0)| <= half
    const double inv8s2 = 1.0 / (8.0 * static_cast<double>(sigma) * sigma); // (m / 2)^2 / 2s^2
    for (int m = -half; m <= half; ++m)
        gauss[static_cast<size_t>(m + half)] = std::exp(-static_cast<double>(m) * m * inv8s2);
    // Sums that do not depend on t0 (t runs symmetrically, so the sum of t is 0).
    double stt = 0, v1 = 0, vt = 0, vv = 0;
    for (int i = -reach; i <= reach; ++i) {
        const double v = prof[static_cast<size_t>(i + reach)];
        stt += static_cast<double>(i) * i;
        v1 += v;
        vt += v * i;
        vv += v * v;
    }
    const double n = 2.0 * reach + 1;
    std::array<float, 2 * kMaxSteps + 1> residual{};
    int bestK = 0;
    float best = std::numeric_limits<float>::max();
    for (int k = -steps; k <= steps; ++k) { // t0 = k / 2
        double s1g = 0, stg = 0, sgg = 0, vg = 0;
        for (int i = -reach; i <= reach; ++i) {
            const double g = gauss[static_cast<size_t>(2 * i - k + half)];
            const double v = prof[static_cast<size_t>(i + reach)];
            s1g += g;
            stg += i * g;
            sgg += g * g;
            vg += v * g;
        }
        const cv::Matx33d A(n, 0.0, s1g, 0.0, stt, stg, s1g, stg, sgg);
        const cv::Vec3d rhs(v1, vt, vg);
        cv::Vec3d beta;
        float r = std::numeric_limits<float>::max();
        // A dip (not a bump), deeper than twice the residual's noise: on a flat or merely
        // sloping profile every t0 fits alike and none is the centre.
        if (solveSpd3(A, rhs, beta)) {
            const double res = std::max(0.0, vv - beta.dot(rhs));
            if (-beta[2] > 2.0 * std::sqrt(res / (n - 3.0)) + 1e-3)
                r = static_cast<float>(res);
        }
        residual[static_cast<size_t>(k + steps)] = r;
        if (r < best) {
            best = r;
            bestK = k;
        }
    }
    if (best == std::numeric_limits<float>::max() || bestK == -steps || bestK == steps)
        return false; // no dip, or the best one at the edge of the search
    const float before = residual[static_cast<size_t>(bestK - 1 + steps)];
    const float after = residual[static_cast<size_t>(bestK + 1 + steps)];
    float t0 = 0.5f * static_cast<float>(bestK);
    const float curv = before - 2.f * best + after;
    if (curv > 0.f && before < std::numeric_limits<float>::max() &&
        after < std::numeric_limits<float>::max())
        t0 += 0.25f * (before - after) / curv;
    shift = t0;
    return true;
}

} // namespace vl::segmentation
