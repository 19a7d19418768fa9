// opencv_gray_code.h - OpenCV's structured_light::GrayCodePattern scheme, as our decoder's input.
//
// OpenCV codes projector pixel j with the Gray code of j itself: one pixel per code, no centring
// shift, ceil(log2 D) bits per axis, most significant bit first (GrayAxis with shift 0 says the
// same). Its acquisition order is col 0 pos, col 0 neg, ..., row n-1 neg, then white, black
// (the order of kamino410's procam-calibration captures); ours starts with white, black.
#pragma once

#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/structured_light/gray_code_pattern.h"

namespace vl::structured_light {

struct OpenCvGrayCode {
    GrayAxis columns;
    GrayAxis rows;

    static OpenCvGrayCode forProjector(cv::Size projectorSize);
    [[nodiscard]] int patternCount() const { return 2 + 2 * (columns.bits + rows.bits); }

    // Headers (no pixel copy) of OpenCV-ordered images in GrayCodeLayout::patternAt order.
    [[nodiscard]] Expected<std::vector<cv::Mat>>
    toLayoutOrder(std::span<const cv::Mat> openCvOrder) const;
};

} // namespace vl::structured_light
