// global_motion.cpp - Lucas-Kanade for a single translation, written out so that it allocates
// nothing per frame (cv::phaseCorrelate and calcOpticalFlowPyrLK allocate internally).
#include "pipeline/tracking/global_motion.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace vl::tracking {

GlobalMotionEstimator::GlobalMotionEstimator(cv::Size frameSize, const GlobalMotionParams& params)
    : params_(params)
    , small_(frameSize.width / params.downscale, frameSize.height / params.downscale)
    , coarse_(small_.width / 2, small_.height / 2) {
    for (cv::Mat* m : {&previous_, &current_, &reference_, &scratch_, &gx_, &gy_})
        m->create(small_, CV_32F);
    for (cv::Mat* m : {&coarseRef_, &coarseCur_, &coarseGx_, &coarseGy_})
        m->create(coarse_, CV_32F);
}

void GlobalMotionEstimator::shrink(const cv::Mat& gray8, cv::Mat& out) const {
    // Area averaging by hand: cv::resize(INTER_AREA) may allocate its tables per call.
    const int d = params_.downscale;
    const float norm = 1.0f / static_cast<float>(d * d);
    for (int y = 0; y < small_.height; ++y) {
        float* o = out.ptr<float>(y);
        for (int x = 0; x < small_.width; ++x)
            o[x] = 0.0f;
        for (int dy = 0; dy < d; ++dy) {
            const uint8_t* row = gray8.ptr<uint8_t>(y * d + dy);
            for (int x = 0; x < small_.width; ++x) {
                const uint8_t* p = row + x * d;
                int s = 0;
                for (int dx = 0; dx < d; ++dx)
                    s += p[dx];
                o[x] += static_cast<float>(s);
            }
        }
        for (int x = 0; x < small_.width; ++x)
            o[x] *= norm;
    }
}

namespace {

// Central-difference gradients of `img` into gx, gy (same size, CV_32F); the border repeats.
void gradients(const cv::Mat& img, cv::Mat& gx, cv::Mat& gy) {
    const int w = img.cols, h = img.rows;
    for (int y = 0; y < h; ++y) {
        const float* r = img.ptr<float>(y);
        const float* up = img.ptr<float>(y > 0 ? y - 1 : y);
        const float* dn = img.ptr<float>(y + 1 < h ? y + 1 : y);
        float* ox = gx.ptr<float>(y);
        float* oy = gy.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            ox[x] = 0.5f * (r[x + 1 < w ? x + 1 : x] - r[x > 0 ? x - 1 : x]);
            oy[x] = 0.5f * (dn[x] - up[x]);
        }
    }
}

// 2 x 2 means of `img` into `out` (half its size, rounded down).
void halve(const cv::Mat& img, cv::Mat& out) {
    for (int y = 0; y < out.rows; ++y) {
        const float* a = img.ptr<float>(2 * y);
        const float* b = img.ptr<float>(2 * y + 1);
        float* o = out.ptr<float>(y);
        for (int x = 0; x < out.cols; ++x)
            o[x] = 0.25f * (a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1]);
    }
}

} // namespace

GlobalMotionEstimator::LevelResult GlobalMotionEstimator::refine(const cv::Mat& ref,
                                                                 const cv::Mat& cur, cv::Mat& gradX,
                                                                 cv::Mat& gradY, cv::Point2d start,
                                                                 int minPixels) const {
    LevelResult out;
    const int w = ref.cols, h = ref.rows;
    const auto bg = static_cast<float>(params_.backgroundLevel);
    gradients(ref, gradX, gradY);

    // Gauss-Newton on the shift: minimise sum (cur(x + s) - ref(x))^2 over textured pixels.
    double sx = start.x, sy = start.y;
    for (int it = 0; it < params_.iterations; ++it) {
        double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
        double e1 = 0, e2 = 0, r1 = 0, r2 = 0;
        int used = 0;
        for (int y = 1; y < h - 1; ++y) {
            const float* r = ref.ptr<float>(y);
            const float* gx = gradX.ptr<float>(y);
            const float* gy = gradY.ptr<float>(y);
            const double yy = y + sy;
            const int y0 = static_cast<int>(std::floor(yy));
            if (y0 < 0 || y0 + 1 >= h)
                continue;
            const auto fy = static_cast<float>(yy - y0);
            const float* c0 = cur.ptr<float>(y0);
            const float* c1 = cur.ptr<float>(y0 + 1);
            for (int x = 1; x < w - 1; ++x) {
                if (r[x] <= bg)
                    continue;
                const double g2 = gx[x] * gx[x] + gy[x] * gy[x];
                if (g2 < 0.25)
                    continue;
                const double xx = x + sx;
                const int x0 = static_cast<int>(std::floor(xx));
                if (x0 < 0 || x0 + 1 >= w)
                    continue;
                const auto fx = static_cast<float>(xx - x0);
                const float c = (1 - fy) * ((1 - fx) * c0[x0] + fx * c0[x0 + 1]) +
                                fy * ((1 - fx) * c1[x0] + fx * c1[x0 + 1]);
                const double e = c - r[x];
                a11 += gx[x] * gx[x];
                a12 += gx[x] * gy[x];
                a22 += gy[x] * gy[x];
                b1 += gx[x] * e;
                b2 += gy[x] * e;
                e1 += e;
                e2 += e * e;
                r1 += r[x];
                r2 += static_cast<double>(r[x]) * r[x];
                ++used;
            }
        }
        const double det = a11 * a22 - a12 * a12;
        if (used < minPixels || det <= 1e-9)
            return {}; // too little of the hand overlaps, or no texture to measure by
        const double dx = (a22 * b1 - a12 * b2) / det;
        const double dy = (a11 * b2 - a12 * b1) / det;
        sx -= dx;
        sy -= dy;
        out.measured = true;
        // The difference's spread about its mean: a change of the light's level alone (the LEDs,
        // the exposure) is not a change of pose.
        const double contrast = r2 / used - (r1 / used) * (r1 / used);
        const double spread = std::max(0.0, e2 / used - (e1 / used) * (e1 / used));
        out.residual = contrast > 1e-9 ? std::sqrt(spread / contrast) : 0.0;
        out.converged = dx * dx + dy * dy < kConvergedStepPx * kConvergedStepPx;
        if (std::abs(sx) > w / 4.0 || std::abs(sy) > h / 4.0) {
            out.converged = false;
            break; // far outside what one step can measure: report it as large motion
        }
        if (dx * dx + dy * dy < 1e-6)
            break;
    }
    out.shift = {sx, sy};
    return out;
}

GlobalMotion GlobalMotionEstimator::estimate(const cv::Mat& ref, const cv::Mat& cur) {
    GlobalMotion m;
    const auto bg = static_cast<float>(params_.backgroundLevel);
    int hand = 0;
    for (int y = 0; y < ref.rows; ++y) {
        const float* r = ref.ptr<float>(y);
        for (int x = 0; x < ref.cols; ++x)
            hand += r[x] > bg ? 1 : 0;
    }
    m.handFraction = static_cast<double>(hand) / (ref.cols * ref.rows);

    // The coarse level first (a quarter of the pixels, so a quarter of them needed), its shift
    // the fine level's start; without a measurement there the fine level starts from zero.
    cv::Point2d start(0, 0);
    if (params_.coarseLevel && coarse_.width >= 8 && coarse_.height >= 8) {
        halve(ref, coarseRef_);
        halve(cur, coarseCur_);
        const LevelResult coarse = refine(coarseRef_, coarseCur_, coarseGx_, coarseGy_, start,
                                          std::max(1, params_.minPixels / 4));
        if (coarse.measured)
            start = 2.0 * coarse.shift;
    }
    const LevelResult fine = refine(ref, cur, gx_, gy_, start, params_.minPixels);
    if (!fine.measured)
        return m;
    // cur(x + s) = ref(x): what was at x in the reference is at x + s now.
    m.shiftPx = fine.shift * params_.downscale;
    m.magnitudePx = std::hypot(m.shiftPx.x, m.shiftPx.y);
    m.valid = true;
    m.converged = fine.converged;
    m.residual = fine.residual;
    return m;
}

GlobalMotion GlobalMotionEstimator::update(const cv::Mat& gray8) {
    shrink(gray8, current_);
    GlobalMotion m;
    if (hasPrevious_)
        m = estimate(previous_, current_);
    else
        m = estimate(current_, current_);
    std::swap(previous_, current_);
    hasPrevious_ = true;
    return m;
}

GlobalMotion GlobalMotionEstimator::compare(const cv::Mat& reference, const cv::Mat& frame) {
    shrink(reference, scratch_);
    shrink(frame, current_);
    return estimate(scratch_, current_);
}

void GlobalMotionEstimator::setReference(const cv::Mat& gray8) {
    shrink(gray8, reference_);
}

GlobalMotion GlobalMotionEstimator::compareToReference(const cv::Mat& gray8) {
    shrink(gray8, current_);
    return estimate(reference_, current_);
}

} // namespace vl::tracking
