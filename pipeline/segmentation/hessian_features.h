// hessian_features.h - multi-scale Hessian eigen-analysis: the four feature images of the IAS
// paper (section 3.1, Fig. 7).
//
// At each scale sigma_k the image is smoothed with a Gaussian and its Hessian taken by finite
// differences; lambda1, lambda2 are its eigenvalues with |lambda1| <= |lambda2| and v1 the
// eigenvector of lambda1 (along a vessel). With vessels bright, a vessel has lambda2 << 0.
//   response_k = -sigma_k^gamma * lambda2_k              (scale-normalised)
//   noise_k    = median over the mask of |response_k|    (robust, vessels are a minority)
//   ratio      = max_k response_k / noise_k
// (a) rough segmentation: ratio > threshold, i.e. response_k > threshold * noise_k at some
//     scale: the paper's per-scale threshold t2, made relative so it holds across exposures;
// (b) vein similarity V = ln(1 + ratio^2) where ratio > 0 (the paper's ln(lambda2^2 + 1) in
//     noise units), 0 elsewhere;
// (c) vein scale: the k maximising response_k;
// (d) vein direction: v1 at that scale.
// The image smoothed at the smallest scale is kept for the both-sides test below.
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/segmentation/segmentation_params.h"

namespace vl::segmentation {

constexpr int kMaxScales = 8;

struct HessianFeatures {
    cv::Mat1b rough;      // (a) 0/1
    cv::Mat1f similarity; // (b) V
    cv::Mat1b scale;      // (c) index into sigma
    cv::Mat1f dirX, dirY; // (d) unit v1; (0,0) where ratio <= 0
    cv::Mat1f ratio;      // max_k response_k / noise_k, signed (< 0: no bright ridge)
    cv::Mat1f fine;       // the input smoothed at sigma[0]
    std::array<float, kMaxScales> sigma{}; // working pixels
    std::array<float, kMaxScales> noise{};
    int scales = 0;
};

// Bilinear sample, border replicated.
float sampleBilinear(const cv::Mat1f& img, float x, float y);

// Is the (bright-vessel) image at (x, y) brighter than sideSigmas best scales away on both
// sides across the vein direction? A vein is darker than the skin on both of its sides; the
// one-sided edge at a mask border (the hand's silhouette, a fundus image's rim), which the
// Hessian answers like a valley, is not.
bool darkerThanBothSides(const HessianFeatures& f, int x, int y, float sideSigmas);

class HessianAnalyzer {
public:
    // Sizes every buffer for frames of this working size, so that later frames of that size
    // allocate nothing whatever their content.
    void reserve(cv::Size workSize);
    // src: the (bright-vessel) image; mask: where the statistics are taken (same size). The
    // features must already have src's size. sigmaScale converts the params' pixels to src's.
    void analyze(const cv::Mat1f& src, const cv::Mat1b& mask, const HessianParams& p,
                 double sigmaScale, HessianFeatures& out);

private:
    cv::Mat1f smooth_, tmp_, response_, bestResp_, hxx_, hxy_, hyy_;
    std::vector<float> taps_, scratch_, samples_;
};

} // namespace vl::segmentation
