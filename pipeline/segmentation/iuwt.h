// iuwt.h - isotropic undecimated wavelet transform (a trous, B3-spline), Starck et al. 2007,
// as used by Bankhead et al. 2012 and the IAS paper for vessel enhancement.
//
// c_0 = image, c_j = c_{j-1} convolved with the B3-spline kernel [1 4 6 4 1]/16 dilated by
// 2^(j-1), wavelet plane w_j = c_{j-1} - c_j. The sum of planes first..last telescopes to
// c_{first-1} - c_last, so only the approximations are computed. With the vessels bright
// (the segmenter inverts dark-vessel images), the enhanced image is positive on vessels.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/segmentation/segmentation_params.h"

namespace vl::segmentation {

class Iuwt {
public:
    // Sizes every buffer for frames of this working size, so that later frames of that size
    // allocate nothing whatever their content.
    void reserve(cv::Size workSize);
    // enhanced = sum of wavelet planes p.firstLevel .. p.lastLevel of src. `smoothed`, when
    // not null, receives c_{firstLevel-1} (the lightly denoised image). The outputs must
    // already have src's size (views of the caller's buffers); src may be a ROI.
    void compute(const cv::Mat1f& src, const IuwtParams& p, cv::Mat1f& enhanced,
                 cv::Mat1f* smoothed = nullptr);
    // contrast = c_{smoothLevel} - c_{backgroundLevel}: the image against its local background,
    // without the band-pass's bias towards one vessel width.
    void contrast(const cv::Mat1f& src, int smoothLevel, int backgroundLevel, cv::Mat1f& out);

private:
    cv::Mat1f a_, b_, tmp_, keep_;
    std::vector<float> scratch_;
};

} // namespace vl::segmentation
