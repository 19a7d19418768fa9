// synthetic_images.h - synthetic vein images with known truth, for the stage tests: dark
// tubes of known width, direction and contrast on a bright background, blurred like
// scattering and with sensor noise, optionally on a lit "hand" against a dark background.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace vl::segmentation::synthetic {

struct Vessel {
    std::vector<cv::Point2f> polyline;
    float width = 8.f;     // px
    float contrast = 0.2f; // fraction of the light absorbed at the centre
};

struct Scene {
    cv::Size size{320, 240};
    float background = 0.7f; // skin brightness, 0..1
    float blurSigma = 1.0f;  // scattering blur, px
    float noise = 0.01f;     // sensor noise (std), 0..1
    uint64_t seed = 1;
    // A lit ellipse ("hand") on a dark background when handAxes is non-zero.
    cv::Point2f handCentre;
    cv::Size2f handAxes;
    float outside = 0.05f; // background brightness outside the hand
};

struct Rendered {
    cv::Mat1b image;      // 8-bit
    cv::Mat1b truth;      // 0/255: within width/2 of a vessel's centreline
    cv::Mat1b centreline; // 0/255: 1-px centrelines
    cv::Mat1b hand;       // 0/255 (all 255 without a hand)
};

Rendered render(const Scene& scene, const std::vector<Vessel>& vessels);

// A straight vessel through `centre` at `angleDeg`, long enough to cross the image.
Vessel straight(cv::Point2f centre, float angleDeg, float length, float width, float contrast);

} // namespace vl::segmentation::synthetic
