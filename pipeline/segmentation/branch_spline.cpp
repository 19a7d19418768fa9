// branch_spline.cpp - see branch_spline.h.
#include "pipeline/segmentation/branch_spline.h"

#include <algorithm>
#include <cmath>

namespace vl::segmentation {

namespace {

// Uniform cubic B-spline basis on one span, local parameter u in [0,1].
inline void basis(float u, float (&b)[4]) {
    const float u2 = u * u, u3 = u2 * u, v = 1.f - u;
    b[0] = v * v * v / 6.f;
    b[1] = (3.f * u3 - 6.f * u2 + 4.f) / 6.f;
    b[2] = (-3.f * u3 + 3.f * u2 + 3.f * u + 1.f) / 6.f;
    b[3] = u3 / 6.f;
}
inline void basisDerivative(float u, float (&d)[4]) {
    const float u2 = u * u, v = 1.f - u;
    d[0] = -0.5f * v * v;
    d[1] = 1.5f * u2 - 2.f * u;
    d[2] = -1.5f * u2 + u + 0.5f;
    d[3] = 0.5f * u2;
}
inline void spanOf(float t, int spans, int& i, float& u) {
    i = std::clamp(static_cast<int>(std::floor(t)), 0, spans - 1);
    u = t - static_cast<float>(i);
}

float bilinear(const cv::Mat1f& img, float x, float y) {
    if (x < 0.f || y < 0.f || x > static_cast<float>(img.cols - 1) ||
        y > static_cast<float>(img.rows - 1))
        return -1e30f;
    const int x0 = std::min(static_cast<int>(x), img.cols - 2 < 0 ? 0 : img.cols - 2);
    const int y0 = std::min(static_cast<int>(y), img.rows - 2 < 0 ? 0 : img.rows - 2);
    const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
    const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
    const float a = img(y0, x0) + fx * (img(y0, x1) - img(y0, x0));
    const float b = img(y1, x0) + fx * (img(y1, x1) - img(y1, x0));
    return a + fy * (b - a);
}

} // namespace

void BranchSpline::reserve(cv::Size s) {
    // A branch has at most as many pixels as the frame; the spline has fewer pieces.
    const size_t n = static_cast<size_t>(s.area()) + 8;
    for (auto* v : {&t_, &weight_, &wt_, &wv_, &wcoef_, &band_, &coef_})
        v->reserve(n);
    for (auto* v : {&values_, &rhs_})
        v->reserve(2 * n);
}

void BranchSpline::refineToRidge(std::span<cv::Point2f> points, const cv::Mat1f& ridge,
                                 const cv::Mat1f& dirX, const cv::Mat1f& dirY) {
    if (points.size() < 3)
        return;
    for (size_t i = 1; i + 1 < points.size(); ++i) {
        cv::Point2f& p = points[i];
        const int x = std::clamp(cvRound(p.x), 0, ridge.cols - 1);
        const int y = std::clamp(cvRound(p.y), 0, ridge.rows - 1);
        const cv::Point2f n(-dirY(y, x), dirX(y, x));
        if (n.x == 0.f && n.y == 0.f)
            continue;
        const float f0 = bilinear(ridge, p.x, p.y);
        const float fm = bilinear(ridge, p.x - n.x, p.y - n.y);
        const float fp = bilinear(ridge, p.x + n.x, p.y + n.y);
        if (f0 < -1e29f || fm < -1e29f || fp < -1e29f)
            continue; // at the image border
        const float curv = fm - 2.f * f0 + fp;
        float shift;
        if (curv < 0.f)
            shift = std::clamp(0.5f * (fm - fp) / curv, -1.f, 1.f);
        else
            shift = fp > fm ? 1.f : (fm > fp ? -1.f : 0.f); // not a peak: step uphill
        p += shift * n;
    }
}

void BranchSpline::solve(std::span<const float> t, std::span<const float> weight, int spans,
                         float lambda, std::span<const float> values, int dims,
                         std::vector<float>& coef) {
    // Normal equations (B'WB + lambda D'D) c = B'W v, symmetric with half-bandwidth 3: stored
    // as band_[j * 4 + k] = A(j, j + k). Solved by a banded Cholesky in place.
    const int n = spans + 3;
    band_.assign(static_cast<size_t>(n) * 4, 0.f);
    rhs_.assign(static_cast<size_t>(n) * dims, 0.f);
    for (size_t p = 0; p < t.size(); ++p) {
        int i;
        float u, b[4];
        spanOf(t[p], spans, i, u);
        basis(u, b);
        const float wp = weight[p];
        for (int a = 0; a < 4; ++a) {
            for (int c = a; c < 4; ++c)
                band_[static_cast<size_t>((i + a) * 4 + (c - a))] += wp * b[a] * b[c];
            for (int d = 0; d < dims; ++d)
                rhs_[static_cast<size_t>((i + a) * dims + d)] += wp * b[a] * values[p * dims + d];
        }
    }
    // Roughness: sum over j of (c[j] - 2 c[j+1] + c[j+2])^2.
    for (int j = 0; j + 2 < n; ++j) {
        const float k[3] = {1.f, -2.f, 1.f};
        for (int a = 0; a < 3; ++a)
            for (int c = a; c < 3; ++c)
                band_[static_cast<size_t>((j + a) * 4 + (c - a))] += lambda * k[a] * k[c];
    }
    // A tiny ridge keeps spans without data (possible with very uneven pixel spacing) solvable.
    for (int j = 0; j < n; ++j)
        band_[static_cast<size_t>(j * 4)] += 1e-6f;
    // Cholesky A = L L' in band storage: L(j+k, j) kept in band_[j*4+k].
    for (int j = 0; j < n; ++j) {
        float diag = band_[static_cast<size_t>(j * 4)];
        for (int k = 1; k <= 3 && j - k >= 0; ++k) {
            const float l = band_[static_cast<size_t>((j - k) * 4 + k)];
            diag -= l * l;
        }
        diag = std::sqrt(std::max(diag, 1e-12f));
        band_[static_cast<size_t>(j * 4)] = diag;
        for (int r = 1; r <= 3 && j + r < n; ++r) {
            float v = band_[static_cast<size_t>(j * 4 + r)];
            // subtract sum_k L(j+r, j-k) L(j, j-k)
            for (int k = 1; k <= 3 && j - k >= 0 && r + k <= 3; ++k)
                v -= band_[static_cast<size_t>((j - k) * 4 + r + k)] *
                     band_[static_cast<size_t>((j - k) * 4 + k)];
            band_[static_cast<size_t>(j * 4 + r)] = v / diag;
        }
    }
    coef.assign(rhs_.begin(), rhs_.end());
    for (int d = 0; d < dims; ++d) {
        // Forward: L y = b.
        for (int j = 0; j < n; ++j) {
            float v = coef[static_cast<size_t>(j * dims + d)];
            for (int k = 1; k <= 3 && j - k >= 0; ++k)
                v -= band_[static_cast<size_t>((j - k) * 4 + k)] *
                     coef[static_cast<size_t>((j - k) * dims + d)];
            coef[static_cast<size_t>(j * dims + d)] = v / band_[static_cast<size_t>(j * 4)];
        }
        // Backward: L' c = y.
        for (int j = n - 1; j >= 0; --j) {
            float v = coef[static_cast<size_t>(j * dims + d)];
            for (int k = 1; k <= 3 && j + k < n; ++k)
                v -= band_[static_cast<size_t>(j * 4 + k)] *
                     coef[static_cast<size_t>((j + k) * dims + d)];
            coef[static_cast<size_t>(j * dims + d)] = v / band_[static_cast<size_t>(j * 4)];
        }
    }
}

float BranchSpline::widthAt(cv::Point2f p, cv::Point2f tan, const cv::Mat1f& iuwt,
                            float edgeFraction, float maxWidth, float fallback,
                            float* centreValue) const {
    const cv::Point2f nrm(-tan.y, tan.x);
    // The centre value: the best of a small search across the line (the spline may sit a
    // fraction of a pixel off the ridge).
    float centre = -1e30f, centreOffset = 0.f;
    for (float o = -1.f; o <= 1.f; o += 0.5f) {
        const float v = bilinear(iuwt, p.x + o * nrm.x, p.y + o * nrm.y);
        if (v > centre) {
            centre = v;
            centreOffset = o;
        }
    }
    *centreValue = std::max(0.f, centre);
    if (!(centre > 0.f))
        return fallback;
    const float thr = edgeFraction * centre;
    const float half = 0.5f * maxWidth;
    constexpr float kStep = 0.25f;
    float extent[2] = {-1.f, -1.f};
    for (int side = 0; side < 2; ++side) {
        const float sgn = side == 0 ? 1.f : -1.f;
        float prev = centre;
        for (float o = kStep; o <= half; o += kStep) {
            const float off = centreOffset + sgn * o;
            const float v = bilinear(iuwt, p.x + off * nrm.x, p.y + off * nrm.y);
            if (v < thr) {
                // Linear interpolation of the crossing between the last two samples.
                const float frac = prev > v ? (prev - thr) / (prev - v) : 1.f;
                extent[side] = o - kStep + frac * kStep;
                break;
            }
            prev = v;
        }
    }
    if (extent[0] < 0.f && extent[1] < 0.f)
        return fallback;
    // One side without an edge (a neighbouring vessel): mirror the other.
    if (extent[0] < 0.f)
        extent[0] = extent[1];
    if (extent[1] < 0.f)
        extent[1] = extent[0];
    return std::min(maxWidth, extent[0] + extent[1]);
}

CenterlineBranch BranchSpline::fit(std::span<const cv::Point2f> pixels, bool pinStart, bool pinEnd,
                                   const cv::Mat1f& iuwt, const cv::Mat1b& scaleIndex,
                                   std::span<const float> scaleWidth, const SplineSettings& s,
                                   CenterlineGraph& graph) {
    CenterlineBranch out;
    out.firstPoint = static_cast<uint32_t>(graph.points.size());
    const size_t n = pixels.size();
    if (n < 2)
        return out;
    // Chord-length parameter.
    t_.resize(n);
    t_[0] = 0.f;
    for (size_t i = 1; i < n; ++i) {
        const cv::Point2f d = pixels[i] - pixels[i - 1];
        t_[i] = t_[i - 1] + std::hypot(d.x, d.y);
    }
    const float length = t_[n - 1];
    if (length < 1e-3f)
        return out;
    const int spans = std::max(1, static_cast<int>(std::lround(length / s.knotSpacing)));
    const float toT = static_cast<float>(spans) / length;
    for (float& t : t_)
        t *= toT;
    weight_.assign(n, 1.f);
    if (pinStart)
        weight_[0] = s.endWeight;
    if (pinEnd)
        weight_[n - 1] = s.endWeight;
    values_.resize(2 * n);
    for (size_t i = 0; i < n; ++i) {
        values_[2 * i] = pixels[i].x;
        values_[2 * i + 1] = pixels[i].y;
    }
    // The penalty is scaled with the data per span so that its effect does not depend on the
    // knot spacing.
    const float lambda = s.smoothness * static_cast<float>(n) / static_cast<float>(spans);
    solve(t_, weight_, spans, lambda, values_, 2, coef_);

    // The fitted curve's own length (the pixel chain's is longer: it zigzags).
    const auto evaluate = [&](float t, cv::Point2f& pos, cv::Point2f& der) {
        int i;
        float u, b[4], db[4];
        spanOf(t, spans, i, u);
        basis(u, b);
        basisDerivative(u, db);
        pos = der = cv::Point2f(0.f, 0.f);
        for (int a = 0; a < 4; ++a) {
            const cv::Point2f c(coef_[static_cast<size_t>((i + a) * 2)],
                                coef_[static_cast<size_t>((i + a) * 2 + 1)]);
            pos += b[a] * c;
            der += db[a] * c;
        }
    };
    float curveLength = 0.f;
    {
        const int steps = 8 * spans;
        cv::Point2f prev, der;
        evaluate(0.f, prev, der);
        for (int k = 1; k <= steps; ++k) {
            cv::Point2f p;
            evaluate(static_cast<float>(spans) * static_cast<float>(k) / static_cast<float>(steps),
                     p, der);
            curveLength += std::hypot(p.x - prev.x, p.y - prev.y);
            prev = p;
        }
    }
    // Resample at the output spacing.
    const int samples =
        std::max(2, static_cast<int>(std::lround(curveLength / s.sampleSpacing)) + 1);
    wt_.resize(static_cast<size_t>(samples));
    wv_.resize(static_cast<size_t>(samples));
    weight_.assign(static_cast<size_t>(samples), 1.f);
    for (int k = 0; k < samples; ++k) {
        const float t =
            static_cast<float>(spans) * static_cast<float>(k) / static_cast<float>(samples - 1);
        CenterlinePoint cp;
        evaluate(t, cp.position, cp.tangent);
        const float tl = std::hypot(cp.tangent.x, cp.tangent.y);
        if (tl > 1e-6f)
            cp.tangent /= tl;
        else
            cp.tangent = {1.f, 0.f};
        const int px = std::clamp(cvRound(cp.position.x), 0, scaleIndex.cols - 1);
        const int py = std::clamp(cvRound(cp.position.y), 0, scaleIndex.rows - 1);
        const float fallback =
            scaleWidth[std::min<size_t>(scaleIndex(py, px), scaleWidth.size() - 1)];
        wt_[static_cast<size_t>(k)] = t;
        wv_[static_cast<size_t>(k)] = widthAt(cp.position, cp.tangent, iuwt, s.widthEdgeFraction,
                                              s.maxWidth, fallback, &cp.contrast);
        graph.points.push_back(cp);
    }
    // The nodes are where the branches meet: the end points sit exactly on them.
    graph.points[out.firstPoint].position = pixels[0];
    graph.points.back().position = pixels[n - 1];
    // Widths smoothed with the same basis (a stronger penalty: widths vary slowly).
    solve(wt_, weight_, spans, 4.f * lambda + 1.f, wv_, 1, wcoef_);
    double widthSum = 0;
    for (int k = 0; k < samples; ++k) {
        int i;
        float u, b[4];
        spanOf(wt_[static_cast<size_t>(k)], spans, i, u);
        basis(u, b);
        float wv = 0.f;
        for (int a = 0; a < 4; ++a)
            wv += b[a] * wcoef_[static_cast<size_t>(i + a)];
        wv = std::clamp(wv, 1.f, s.maxWidth);
        graph.points[out.firstPoint + static_cast<size_t>(k)].width = wv;
        widthSum += wv;
    }
    out.pointCount = static_cast<uint32_t>(samples);
    out.length = curveLength;
    out.meanWidth = static_cast<float>(widthSum / samples);
    return out;
}

} // namespace vl::segmentation
