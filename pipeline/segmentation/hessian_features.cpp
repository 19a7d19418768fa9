// hessian_features.cpp - see hessian_features.h.
#include "pipeline/segmentation/hessian_features.h"

#include <algorithm>
#include <cmath>

#include "pipeline/segmentation/image_kernels.h"

namespace vl::segmentation {

namespace {

// lambda2 (the eigenvalue of larger magnitude) of [a b; b c].
inline float lambda2Of(float a, float b, float c) {
    const float mean = 0.5f * (a + c);
    const float half = 0.5f * (a - c);
    const float d = std::sqrt(half * half + b * b);
    return mean >= 0.f ? mean + d : mean - d;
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

    best.setTo(-1e30f);
    out.ratio.setTo(-1e30f);
    out.scale.setTo(0);
    for (int k = 0; k < n; ++k) {
        const float sigma = out.sigma[static_cast<size_t>(k)];
        kernels::gaussianKernel(sigma, taps_);
        kernels::convolveSeparable(src, taps_, 1, tmp, smooth, scratch_);
        if (k == 0)
            smooth.copyTo(out.fine);
        const float norm = std::pow(sigma, static_cast<float>(p.gamma));
        // response = -sigma^gamma * lambda2, kept with the Hessian for the direction later.
        for (int y = 0; y < h; ++y) {
            const float* __restrict up = smooth.ptr<float>(std::max(0, y - 1));
            const float* __restrict c = smooth.ptr<float>(y);
            const float* __restrict dn = smooth.ptr<float>(std::min(h - 1, y + 1));
            float* __restrict r = resp.ptr<float>(y);
            for (int x = 0; x < w; ++x) {
                const int xl = x > 0 ? x - 1 : 0;
                const int xr = x < w - 1 ? x + 1 : w - 1;
                const float a = c[xl] - 2.f * c[x] + c[xr];
                const float cc = up[x] - 2.f * c[x] + dn[x];
                const float b = 0.25f * (dn[xr] - dn[xl] - up[xr] + up[xl]);
                r[x] = -norm * lambda2Of(a, b, cc);
            }
        }
        const float noise = std::max(
            1e-12f, kernels::sampleQuantile(resp, mask, 2, 0.5, /*absolute=*/true, samples_));
        out.noise[static_cast<size_t>(k)] = noise;
        const float invNoise = 1.f / noise;
        for (int y = 0; y < h; ++y) {
            const float* __restrict up = smooth.ptr<float>(std::max(0, y - 1));
            const float* __restrict c = smooth.ptr<float>(y);
            const float* __restrict dn = smooth.ptr<float>(std::min(h - 1, y + 1));
            const float* __restrict r = resp.ptr<float>(y);
            float* __restrict bst = best.ptr<float>(y);
            float* __restrict rat = out.ratio.ptr<float>(y);
            uint8_t* __restrict sc = out.scale.ptr<uint8_t>(y);
            float* __restrict a = hxx.ptr<float>(y);
            float* __restrict bb = hxy.ptr<float>(y);
            float* __restrict cc = hyy.ptr<float>(y);
            for (int x = 0; x < w; ++x) {
                rat[x] = std::max(rat[x], r[x] * invNoise);
                if (r[x] > bst[x]) {
                    bst[x] = r[x];
                    sc[x] = static_cast<uint8_t>(k);
                    const int xl = x > 0 ? x - 1 : 0;
                    const int xr = x < w - 1 ? x + 1 : w - 1;
                    a[x] = c[xl] - 2.f * c[x] + c[xr];
                    cc[x] = up[x] - 2.f * c[x] + dn[x];
                    bb[x] = 0.25f * (dn[xr] - dn[xl] - up[xr] + up[xl]);
                }
            }
        }
    }
    const float thr = static_cast<float>(p.threshold);
    // (d) the direction image, from the Hessian at each pixel's best scale.
    for (int y = 0; y < h; ++y) {
        const float* __restrict rat = out.ratio.ptr<float>(y);
        const float* __restrict a = hxx.ptr<float>(y);
        const float* __restrict bb = hxy.ptr<float>(y);
        const float* __restrict cc = hyy.ptr<float>(y);
        float* __restrict dx = out.dirX.ptr<float>(y);
        float* __restrict dy = out.dirY.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            if (rat[x] <= 0.f) {
                dx[x] = 0.f;
                dy[x] = 0.f;
                continue;
            }
            // v1 = eigenvector of the smaller-magnitude eigenvalue lambda1 (along the vessel):
            // with lambda2 < 0 that is the larger eigenvalue, lambda1 = mean + d.
            const float mean = 0.5f * (a[x] + cc[x]);
            const float half = 0.5f * (a[x] - cc[x]);
            const float d = std::sqrt(half * half + bb[x] * bb[x]);
            const float l1 = mean + d;
            // Two algebraically equal forms; take the better conditioned one.
            float ex = bb[x], ey = l1 - a[x];
            const float fx = l1 - cc[x], fy = bb[x];
            if (fx * fx + fy * fy > ex * ex + ey * ey) {
                ex = fx;
                ey = fy;
            }
            const float len = std::sqrt(ex * ex + ey * ey);
            if (len > 1e-20f) {
                dx[x] = ex / len;
                dy[x] = ey / len;
            } else {
                dx[x] = 1.f; // isotropic: any direction
                dy[x] = 0.f;
            }
        }
    }
    for (int y = 0; y < h; ++y) {
        const float* __restrict rat = out.ratio.ptr<float>(y);
        const uint8_t* __restrict m = mask.ptr<uint8_t>(y);
        uint8_t* __restrict rough = out.rough.ptr<uint8_t>(y);
        float* __restrict v = out.similarity.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            const float r = rat[x];
            rough[x] = (r > thr && m[x]) ? 1 : 0;
            v[x] = r > 0.f ? std::log1p(r * r) : 0.f;
        }
    }
}

} // namespace vl::segmentation
