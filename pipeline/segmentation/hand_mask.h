// hand_mask.h - where the hand is in a NIR frame: the lit skin against the dark background.
//
// The daemon's worker segments only inside the hand (DESIGN.md: pair -> hand mask ->
// segmentation), and no hand means blank. The frame (at working resolution) is box-blurred,
// thresholded by Otsu's method (thresholdScale < 1 moves the threshold towards the darkest
// value), the largest bright component kept and
// its holes filled (veins and tendons are darker than the skin around them but inside the
// hand), optionally opened with a square as wide as a finger (the dorsal veins are sought on
// the back of the hand and the forearm; the folds at the roots of the fingers are dark lines
// that look like veins; a margin of fingerRootMarginPx from every removed part keeps out the
// folds that reach into the back of the hand), then eroded by borderPx so that the silhouette's
// dark rim, an edge that the Hessian would answer like a vein, stays out.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/segmentation/segmentation_params.h"

namespace vl::segmentation {

class HandMasker {
public:
    // Sizes every buffer for frames of this working size, so that later frames of that size
    // allocate nothing whatever their content.
    void reserve(cv::Size workSize);
    // image: working-resolution intensities, or any increasing function of them (the log);
    // `inverted` when they decrease with the intensity (the segmenter's bright-vessel image).
    // pxScale converts the params' input pixels to working pixels. mask (0/1, image's size) is
    // written; returns the mask's share of the image (0 when it is below minAreaFraction: no hand).
    // `core`, when given, receives the mask opened by the finger width (where veins are sought;
    // the whole hand still serves for the statistics and the continuation outside it, so that
    // the cut across a finger's root is no edge).
    double compute(const cv::Mat1f& image, bool inverted, const HandMaskParams& p, double pxScale,
                   cv::Mat1b& mask, cv::Mat1b* core = nullptr);

    // Convenience for callers at the input resolution: an 8- or 16-bit frame, analysed at
    // 1/downsample; mask (0/255) at the input size. Allocates (not for the per-frame path).
    double compute(const cv::Mat& frame, int downsample, const HandMaskParams& p, cv::Mat1b& mask);

private:
    cv::Mat1f smooth_, tmp_, work_, frameWork_;
    cv::Mat1b small_, removed_, visited_, erodeTmp_;
    std::vector<float> taps_, scratch_;
    std::vector<int> stack_, members_;
};

} // namespace vl::segmentation
