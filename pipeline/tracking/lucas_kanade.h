// lucas_kanade.h - pyramidal Lucas-Kanade tracking of single points (Bouguet's formulation),
// the tracker of the NIR stereo paper (seed 001), written out so that it allocates nothing:
// the template window lives on the stack and the pyramids are prebuilt (image_pyramid.h).
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/tracking/image_pyramid.h"

namespace vl::tracking {

struct LucasKanadeParams {
    int windowRadius = 7;    // half window, level pixels (at most kMaxRadius)
    int iterations = 12;     // per level
    double epsilonPx = 0.02; // stop when the update is smaller, level pixels
    double minEigen = 1e-3;  // smallest eigenvalue of the structure tensor per window pixel
};

class LucasKanade {
public:
    static constexpr int kMaxRadius = 10;

    explicit LucasKanade(const LucasKanadeParams& params = {})
        : params_(params) {}

    // Tracks `from` (input pixels) from `prev` to `next`; `guess` is where to start looking
    // (input pixels, e.g. `from`). False when the window leaves the image, lacks texture, or
    // does not converge. `residual` receives the mean absolute intensity error (8-bit units).
    bool track(const ImagePyramid& prev, const ImagePyramid& next, cv::Point2f from,
               cv::Point2f guess, cv::Point2f& to, float* residual = nullptr) const;

private:
    LucasKanadeParams params_;
};

} // namespace vl::tracking
