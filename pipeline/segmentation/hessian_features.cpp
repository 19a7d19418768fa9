// hessian_features.cpp - see hessian_features.h.
#include "pipeline/segmentation/hessian_features.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "pipeline/segmentation/image_kernels.h"

namespace vl::segmentation {

namespace {

// lambda2 (the eigenvalue of larger magnitude) of [a b; b c].
inline float lambda2Of(float a, float b, float c) {
    const float mean = 0.5f * (a + c);
    const float half = 0.5f * (a - c);
    const float d = std::sqrt(half * half + b * b);
    return mean + (mean >= 0.f ? d : -d); // a select, not a branch: vectorises
}

// m ? a : b by bit masks: the same value as the ternary, in a form GCC 12 vectorises (it takes
// ternaries that store to several arrays for control flow, and leaves such a loop branchy).
inline float pick(bool m, float a, float b) {
    const uint32_t k = 0u - static_cast<uint32_t>(m);
    return std::bit_cast<float>((std::bit_cast<uint32_t>(a) & k) |
                                (std::bit_cast<uint32_t>(b) & ~k));
}

// One row's best scale so far (x in 1 .. w-2; the caller does the two edge pixels): where the
// response r beats bst, the scale index k and the Hessian by finite differences of the rows
// up, c, dn. A function of its own so that the pointers are restrict parameters: as
// block-scope restrict pointers inside the row loop GCC does not vectorise it.
void keepBetterScale(int w, const float* __restrict up, const float* __restrict c,
                     const float* __restrict dn, const float* __restrict r, float* __restrict bst,
                     uint8_t* __restrict sc, uint8_t k, float* __restrict ha, float* __restrict hb,
                     float* __restrict hc) {
    for (int x = 1; x < w - 1; ++x) // the index first, while bst is still the old best
        sc[x] = r[x] > bst[x] ? k : sc[x];
    for (int x = 1; x < w - 1; ++x) {
        const float a = c[x - 1] - 2.f * c[x] + c[x + 1];
        const float cc = up[x] - 2.f * c[x] + dn[x];
        const float b = 0.25f * (dn[x + 1] - dn[x - 1] - up[x + 1] + up[x - 1]);
        const bool better = r[x] > bst[x];
        bst[x] = pick(better, r[x], bst[x]);
        ha[x] = pick(better, a, ha[x]);
        hb[x] = pick(better, b, hb[x]);
        hc[x] = pick(better, cc, hc[x]);
    }
}

} // namespace

float sampleBilinear(const cv::Mat1f& img, float x, float y) {
    x = std::clamp(x, 0.f, static_cast<float>(img.cols - 1));
    y = std::clamp(y, 0.f, static_cast<float>(img.rows - 1));
    const int x0 = std::min(static_cast<int>(x), img.cols - 2 < 0 ? 0 : img.cols - 2);
    const int y0 = std::min(static_cast<int>(y), img.rows - 2 < 0 ? 0 : img.rows - 2);
    const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
    const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
    const float a = img(y0, x0) + fx * (img(y0, x1) - img(y0, x0));
    const float b = img(y1, x0) + fx * (img(y1, x1) - img(y1, x0));
    return a + fy * (b - a);
}

bool darkerThanBothSides(const HessianFeatures& f, int x, int y, float sideSigmas) {
    const float d = std::max(1.f, sideSigmas * f.sigma[f.scale(y, x)]);
    const float nx = -f.dirY(y, x) * d, ny = f.dirX(y, x) * d;
    const float fx = static_cast<float>(x), fy = static_cast<float>(y);
    const float a = sampleBilinear(f.fine, fx + nx, fy + ny);
    const float b = sampleBilinear(f.fine, fx - nx, fy - ny);
    return f.fine(y, x) > std::max(a, b);
}

void HessianAnalyzer::reserve(cv::Size s) {
    for (cv::Mat1f* m : {&smooth_, &tmp_, &response_, &bestResp_, &hxx_, &hxy_, &hyy_})
        kernels::viewOf(*m, s);
    taps_.reserve(1024);
    scratch_.reserve(static_cast<size_t>(s.width) + 2048);
    samples_.reserve(static_cast<size_t>(s.area()) / 4 + 16);
}

void HessianAnalyzer::analyze(const cv::Mat1f& src, const cv::Mat1b& mask, const HessianParams& p,
                              double sigmaScale, HessianFeatures& out) {
    const cv::Size size = src.size();
    const int w = size.width;
    const int h = size.height;
    cv::Mat1f smooth = kernels::viewOf(smooth_, size);
    cv::Mat1f tmp = kernels::viewOf(tmp_, size);
    cv::Mat1f resp = kernels::viewOf(response_, size);
    cv::Mat1f best = kernels::viewOf(bestResp_, size);
    cv::Mat1f hxx = kernels::viewOf(hxx_, size);
    cv::Mat1f hxy = kernels::viewOf(hxy_, size);
    cv::Mat1f hyy = kernels::viewOf(hyy_, size);
    CV_Assert(out.rough.size() == size && out.ratio.size() == size);

    const int n = std::clamp(p.scales, 1, kMaxScales);
    out.scales = n;
    const double s0 = std::max(0.5, p.sigmaMinPx * sigmaScale);
    const double s1 = std::max(s0, p.sigmaMaxPx * sigmaScale);
    for (int k = 0; k < n; ++k)
        out.sigma[static_cast<size_t>(k)] =
            static_cast<float>(n == 1 ? s0 : s0 * std::pow(s1 / s0, double(k) / (n - 1)));

    kernels::fill(best, -1e30f);
    kernels::fill(out.ratio, -1e30f);
    kernels::fill(out.scale, 0);
    for (int k = 0; k < n; ++k) {
        const float sigma = out.sigma[static_cast<size_t>(k)];
        kernels::gaussianKernel(sigma, taps_);
        kernels::convolveSeparable(src, taps_, 1, tmp, smooth, scratch_);
        if (k == 0)
            kernels::copy(smooth, out.fine);
        const float norm = std::pow(sigma, static_cast<float>(p.gamma));
        const uint8_t kk = static_cast<uint8_t>(k);
        // Per row: the Hessian by finite differences, response = -sigma^gamma * lambda2, and
        // the best scale so far (by response) with its Hessian, kept for the direction.
        for (int y = 0; y < h; ++y) {
            const float* __restrict up = smooth.ptr<float>(std::max(0, y - 1));
            const float* __restrict c = smooth.ptr<float>(y);
            const float* __restrict dn = smooth.ptr<float>(std::min(h - 1, y + 1));
            float* __restrict r = resp.ptr<float>(y);
            float* __restrict bst = best.ptr<float>(y);
            uint8_t* __restrict sc = out.scale.ptr<uint8_t>(y);
            float* __restrict ha = hxx.ptr<float>(y);
            float* __restrict hb = hxy.ptr<float>(y);
            float* __restrict hc = hyy.ptr<float>(y);
            // Two passes, both vectorised: the response (the square root dominates), then the
            // best scale so far with its Hessian where the response beats it.
            const auto hessianAt = [&](int x, int xl, int xr, float& a, float& b, float& cc) {
                a = c[xl] - 2.f * c[x] + c[xr];
                cc = up[x] - 2.f * c[x] + dn[x];
                b = 0.25f * (dn[xr] - dn[xl] - up[xr] + up[xl]);
            };
            for (int x = 1; x < w - 1; ++x) {
                float a, b, cc;
                hessianAt(x, x - 1, x + 1, a, b, cc);
                r[x] = -norm * lambda2Of(a, b, cc);
            }
            for (const int x : {0, w - 1}) {
                float a, b, cc;
                hessianAt(x, std::max(0, x - 1), std::min(w - 1, x + 1), a, b, cc);
                r[x] = -norm * lambda2Of(a, b, cc);
            }
            keepBetterScale(w, up, c, dn, r, bst, sc, kk, ha, hb, hc);
            for (const int x : {0, w - 1}) {
                if (!(r[x] > bst[x]))
                    continue;
                bst[x] = r[x];
                sc[x] = kk;
                hessianAt(x, std::max(0, x - 1), std::min(w - 1, x + 1), ha[x], hb[x], hc[x]);
            }
        }
        const float noise = std::max(
            1e-12f, kernels::sampleQuantile(resp, mask, 2, 0.5, /*absolute=*/true, samples_));
        out.noise[static_cast<size_t>(k)] = noise;
        // The per-scale threshold t2_k = threshold * (sigma_k / sigma_min)^thresholdSlope is
        // folded into the ratio, so that `ratio > threshold` is the rough test at every scale.
        const float slope = static_cast<float>(std::pow(sigma / out.sigma[0], -p.thresholdSlope));
        const float invNoise = slope / noise;
        for (int y = 0; y < h; ++y) {
            const float* __restrict r = resp.ptr<float>(y);
            float* __restrict rat = out.ratio.ptr<float>(y);
            for (int x = 0; x < w; ++x)
                rat[x] = std::max(rat[x], r[x] * invNoise);
        }
    }
    const float thr = static_cast<float>(p.threshold);
    // (d) the direction image, from the Hessian at each pixel's best scale: v1, the
    // eigenvector of the smaller-magnitude eigenvalue lambda1 (along the vessel). With
    // lambda2 < 0 that is the larger eigenvalue, lambda1 = mean + d. Of its two algebraically
    // equal forms the better conditioned one is taken; (0, 0) where there is no ridge.
    for (int y = 0; y < h; ++y) {
        const float* __restrict rat = out.ratio.ptr<float>(y);
        const float* __restrict a = hxx.ptr<float>(y);
        const float* __restrict bb = hxy.ptr<float>(y);
        const float* __restrict cc = hyy.ptr<float>(y);
        float* __restrict dx = out.dirX.ptr<float>(y);
        float* __restrict dy = out.dirY.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            const float mean = 0.5f * (a[x] + cc[x]);
            const float half = 0.5f * (a[x] - cc[x]);
            const float d = std::sqrt(half * half + bb[x] * bb[x]);
            const float l1 = mean + d;
            const float e1x = bb[x], e1y = l1 - a[x];
            const float e2x = l1 - cc[x], e2y = bb[x];
            const float n1 = e1x * e1x + e1y * e1y, n2 = e2x * e2x + e2y * e2y;
            const bool second = n2 > n1;
            const float ex = second ? e2x : e1x, ey = second ? e2y : e1y;
            const float len2 = second ? n2 : n1;
            const bool valid = len2 > 1e-30f;
            // Computed for every pixel (an unconditional division vectorises; a guarded one
            // may not be executed speculatively), used where valid.
            const float inv = 1.f / std::sqrt(std::max(len2, 1e-30f));
            const bool ridge = rat[x] > 0.f;
            // Isotropic Hessian: any direction will do.
            dx[x] = ridge ? (valid ? ex * inv : 1.f) : 0.f;
            dy[x] = ridge ? (valid ? ey * inv : 0.f) : 0.f;
        }
    }
    // Optional: the ratio averaged along the vein direction over +-alongPx. Veins are long and
    // noise is not: this integrates a faint vein's response along it (as a matched filter's
    // long kernel does) before the rough threshold.
    if (const int along = static_cast<int>(std::lround(p.alongPx * sigmaScale)); along > 0) {
        cv::Mat1f sm = resp; // free now: reused for the averaged ratio
        for (int y = 0; y < h; ++y) {
            const float* __restrict rat = out.ratio.ptr<float>(y);
            const float* __restrict ux = out.dirX.ptr<float>(y);
            const float* __restrict uy = out.dirY.ptr<float>(y);
            float* __restrict o = sm.ptr<float>(y);
            for (int x = 0; x < w; ++x) {
                if (rat[x] <= 0.f) {
                    o[x] = rat[x];
                    continue;
                }
                float sum = rat[x];
                int cnt = 1;
                for (int k = 1; k <= along; ++k)
                    for (int sgn = -1; sgn <= 1; sgn += 2) {
                        const float t = static_cast<float>(sgn * k);
                        const int xx =
                            static_cast<int>(std::lround(static_cast<float>(x) + t * ux[x]));
                        const int yy =
                            static_cast<int>(std::lround(static_cast<float>(y) + t * uy[x]));
                        if (xx < 0 || yy < 0 || xx >= w || yy >= h)
                            continue;
                        sum += std::max(0.f, out.ratio(yy, xx));
                        ++cnt;
                    }
                o[x] = sum / static_cast<float>(cnt);
            }
        }
        kernels::copy(sm, out.ratio);
    }
    for (int y = 0; y < h; ++y) {
        const float* __restrict rat = out.ratio.ptr<float>(y);
        const uint8_t* __restrict m = mask.ptr<uint8_t>(y);
        uint8_t* __restrict rough = out.rough.ptr<uint8_t>(y);
        float* __restrict v = out.similarity.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            const float r = rat[x];
            rough[x] = (r > thr && m[x]) ? 1 : 0;
            v[x] = (r > 0.f && m[x]) ? std::log1p(r * r) : 0.f;
        }
    }
}

} // namespace vl::segmentation
