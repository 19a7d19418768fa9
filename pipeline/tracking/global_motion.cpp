// global_motion.cpp - Lucas-Kanade for a single translation, written out so that it allocates
// nothing per frame (cv::phaseCorrelate and calcOpticalFlowPyrLK allocate internally).
#include "pipeline/tracking/global_motion.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace vl::tracking {

GlobalMotionEstimator::GlobalMotionEstimator(cv::Size frameSize, const GlobalMotionParams& params)
    : params_(params)
    , small_(frameSize.width / params.downscale, frameSize.height / params.downscale) {
    for (cv::Mat* m : {&previous_, &current_, &reference_, &scratch_, &gx_, &gy_})
        m->create(small_, CV_32F);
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

GlobalMotion GlobalMotionEstimator::estimate(const cv::Mat& ref, const cv::Mat& cur) {
    GlobalMotion m;
    const int w = small_.width, h = small_.height;
    const auto bg = static_cast<float>(params_.backgroundLevel);

    // Gradients of the reference (central differences) and the hand's share of the view.
    int hand = 0;
    for (int y = 0; y < h; ++y) {
        const float* r = ref.ptr<float>(y);
        float* gx = gx_.ptr<float>(y);
        float* gy = gy_.ptr<float>(y);
        const float* up = ref.ptr<float>(y > 0 ? y - 1 : y);
        const float* dn = ref.ptr<float>(y + 1 < h ? y + 1 : y);
        for (int x = 0; x < w; ++x) {
            gx[x] = 0.5f * (r[x + 1 < w ? x + 1 : x] - r[x > 0 ? x - 1 : x]);
            gy[x] = 0.5f * (dn[x] - up[x]);
            hand += r[x] > bg ? 1 : 0;
        }
    }
    m.handFraction = static_cast<double>(hand) / (w * h);

    // Gauss-Newton on the shift: minimise sum (cur(x + s) - ref(x))^2 over textured pixels.
    double sx = 0, sy = 0;
    for (int it = 0; it < params_.iterations; ++it) {
        double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
        int used = 0;
        for (int y = 1; y < h - 1; ++y) {
            const float* r = ref.ptr<float>(y);
            const float* gx = gx_.ptr<float>(y);
            const float* gy = gy_.ptr<float>(y);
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
                ++used;
            }
        }
        const double det = a11 * a22 - a12 * a12;
        if (used < params_.minPixels || det <= 1e-9)
            return m;
        const double dx = (a22 * b1 - a12 * b2) / det;
        const double dy = (a11 * b2 - a12 * b1) / det;
        sx -= dx;
        sy -= dy;
        if (std::abs(sx) > w / 4.0 || std::abs(sy) > h / 4.0)
            break; // far outside what one step can measure: report it as large motion
        if (dx * dx + dy * dy < 1e-6)
            break;
    }
    // cur(x + s) = ref(x): what was at x in the reference is at x + s now.
    m.shiftPx = {sx * params_.downscale, sy * params_.downscale};
    m.magnitudePx = std::hypot(m.shiftPx.x, m.shiftPx.y);
    m.valid = true;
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
