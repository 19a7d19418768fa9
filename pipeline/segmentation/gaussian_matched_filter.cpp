// gaussian_matched_filter.cpp - see gaussian_matched_filter.h.
#include "pipeline/segmentation/gaussian_matched_filter.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "pipeline/segmentation/hand_mask.h"
#include "pipeline/segmentation/image_kernels.h"

namespace vl::segmentation {

void GaussianMatchedFilter::makeKernels(double sigma, double length, int angles,
                                        std::vector<cv::Mat1f>& out) {
    out.clear();
    const double halfL = 0.5 * length;
    const double reachX = 3.0 * sigma;
    const int r = static_cast<int>(std::ceil(std::hypot(reachX, halfL)));
    for (int a = 0; a < angles; ++a) {
        const double th = CV_PI * a / angles;
        const double c = std::cos(th), s = std::sin(th);
        cv::Mat1f k(2 * r + 1, 2 * r + 1, 0.f);
        cv::Mat1b support(2 * r + 1, 2 * r + 1, uint8_t{0});
        double sum = 0;
        int n = 0;
        for (int y = -r; y <= r; ++y)
            for (int x = -r; x <= r; ++x) {
                // u across the vessel, v along it (the vessel runs along angle th).
                const double u = -s * x + c * y;
                const double v = c * x + s * y;
                if (std::abs(u) > reachX || std::abs(v) > halfL)
                    continue;
                const double g = std::exp(-0.5 * u * u / (sigma * sigma));
                k(y + r, x + r) = static_cast<float>(g);
                support(y + r, x + r) = 1;
                sum += g;
                ++n;
            }
        // Zero mean over the support: a flat background gives no response.
        const float mean = static_cast<float>(sum / std::max(1, n));
        for (int y = 0; y < k.rows; ++y)
            for (int x = 0; x < k.cols; ++x)
                if (support(y, x))
                    k(y, x) -= mean;
        out.push_back(k);
    }
}

Status GaussianMatchedFilter::run(const cv::Mat& image, const cv::Mat& fov,
                                  const SegmentationParams& p, GmfResult& out) {
    if (image.empty() || image.channels() != 1 ||
        (image.depth() != CV_8U && image.depth() != CV_16U && image.depth() != CV_32F))
        return Error::badInput("image: a single-channel 8-bit, 16-bit or float image expected");
    if (!fov.empty() && (fov.size() != image.size() || fov.type() != CV_8UC1))
        return Error::badInput("fov: an 8-bit mask of the image's size expected");
    const int f = std::clamp(p.downsample, 1, 8);
    if (Status s = kernels::checkImageSize(image.size(), f, 8); !s)
        return s;
    cv::Mat1f work;
    std::vector<float> scratch;
    kernels::downsampleBox(image, f, p.darkVessels, /*logScale=*/false, work, scratch);
    cv::Mat1b mask(work.size(), uint8_t{1});
    if (!fov.empty()) {
        kernels::downsampleMask(fov, f, mask);
    } else if (p.hand.enabled) {
        HandMasker hand;
        hand.compute(work, p.darkVessels, p.hand, 1.0 / f, mask);
    }
    // Continue the image smoothly outside the mask so its border is no vessel.
    cv::Mat_<uint16_t> distance;
    std::vector<int> order;
    const double sigma = p.gmf.sigmaPx / f;
    const double length = p.gmf.lengthPx / f;
    kernels::fillOutsideMask(work, mask, static_cast<int>(std::ceil(3 * sigma + length)), distance,
                             order);
    std::vector<cv::Mat1f> bank;
    makeKernels(sigma, length, std::max(1, p.gmf.angles), bank);
    cv::Mat1f best(work.size(), -1e30f), r;
    for (const cv::Mat1f& k : bank) {
        cv::filter2D(work, r, CV_32F, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
        best = cv::max(best, r);
    }
    cv::Scalar mean, sd;
    cv::meanStdDev(best, mean, sd, mask);
    const double thr = mean[0] + p.gmf.threshold * sd[0];
    cv::Mat1b small = (best > thr) & (mask > 0);
    small /= 255;
    {
        cv::Mat1b visited;
        std::vector<int> stack, members;
        const int minArea = static_cast<int>(std::lround(p.gmf.minComponentAreaPx2 / (f * f)));
        kernels::removeSmallComponents(small, minArea, visited, stack, members);
    }
    // Soft response: scaled to 0..1 by a high quantile inside the mask.
    std::vector<float> samples;
    const float hi = std::max(1e-9f, kernels::sampleQuantile(best, mask, 1, 0.995, false, samples));
    cv::Mat1f soft = best / hi;
    soft = cv::max(soft, 0.f);
    soft = cv::min(soft, 1.f);
    soft.setTo(0, mask == 0);
    // Back to the input size.
    const cv::Rect all(0, 0, image.cols, image.rows);
    cv::Mat1f smallF;
    small.convertTo(smallF, CV_32F);
    out.mask.create(image.size());
    std::vector<float> up;
    kernels::upsampleThreshold(smallF, f, all, 0.5f, 255, out.mask, up);
    out.response.create(image.size());
    kernels::upsampleBilinear(soft, f, all, out.response, up);
    if (!fov.empty()) {
        out.mask.setTo(0, fov == 0);
        out.response.setTo(0, fov == 0);
    }
    return {};
}

} // namespace vl::segmentation
