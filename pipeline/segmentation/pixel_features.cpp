// pixel_features.cpp - see pixel_features.h.
#include "pipeline/segmentation/pixel_features.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "pipeline/segmentation/image_kernels.h"
#include "pipeline/segmentation/iuwt.h"

namespace vl::segmentation {
namespace {

constexpr std::array<double, 4> kGaborScales = {2.0, 3.0, 4.0, 5.0};
constexpr int kGaborAngles = 18;
constexpr int kLineWindow = 15;
constexpr int kLineAngles = 12;
constexpr std::array<double, 5> kHessianScales = {1.0, 1.5, 2.0, 3.0, 4.0};
constexpr int kIuwtPlanes = 5;
constexpr int kBackgroundPx = 31;
constexpr double kEdgeDistanceClampPx = 10.0;
// Enough rings of neighbour means to cover what the largest filter (the 31 px Gabor kernel
// and the 31 px background mean) reads beyond the FOV's rim.
constexpr int kExtendRings = 50;

cv::Mat1f maxOver(const cv::Mat1f& src, const std::vector<cv::Mat1f>& kernels) {
    cv::Mat1f best, response;
    for (const auto& k : kernels) {
        cv::filter2D(src, response, CV_32F, k);
        if (best.empty())
            best = response.clone();
        else
            best = cv::max(best, response);
    }
    return best;
}

std::vector<cv::Mat1f> gaborKernels(double scale) {
    std::vector<cv::Mat1f> out;
    const int size = static_cast<int>(6 * scale) | 1;
    for (int a = 0; a < kGaborAngles; ++a) {
        const double theta = std::numbers::pi * a / kGaborAngles;
        cv::Mat1f k = cv::getGaborKernel({size, size}, scale, theta, 4.0 * scale, 0.5, 0.0, CV_32F);
        k -= cv::mean(k)[0]; // zero mean: no answer to flat illumination
        out.push_back(k);
    }
    return out;
}

// Line detector responses for every length 1, 3, .. kLineWindow: for each orientation the mean
// of the pixels on a line through the pixel (offsets t = -(L-1)/2 .. (L-1)/2 along it), grown
// two pixels at a time from the shorter line, the best orientation minus the window's mean.
// Sums of shifted views of a padded copy: ~100 image additions instead of 96 filter2D calls.
void lineResponses(const cv::Mat1f& src, std::vector<cv::Mat1f>& maps) {
    constexpr int kHalf = kLineWindow / 2;
    cv::Mat1f padded;
    cv::copyMakeBorder(src, padded, kHalf, kHalf, kHalf, kHalf, cv::BORDER_REFLECT_101);
    const auto shifted = [&](int dx, int dy) {
        return padded(cv::Rect(kHalf + dx, kHalf + dy, src.cols, src.rows));
    };
    cv::Mat1f windowMean;
    cv::blur(src, windowMean, {kLineWindow, kLineWindow}, {-1, -1}, cv::BORDER_REFLECT_101);
    const size_t first = maps.size();
    for (int l = 1; l <= kLineWindow; l += 2)
        maps.emplace_back(src.size(), -std::numeric_limits<float>::infinity());
    cv::Mat1f sum, mean;
    for (int a = 0; a < kLineAngles; ++a) {
        const double theta = std::numbers::pi * a / kLineAngles;
        const double c = std::cos(theta), s = std::sin(theta);
        src.copyTo(sum);
        for (int half = 0; half <= kHalf; ++half) {
            if (half > 0)
                for (int sign : {-1, 1}) {
                    const int dx = static_cast<int>(std::lround(sign * half * c));
                    const int dy = static_cast<int>(std::lround(sign * half * s));
                    sum += shifted(dx, dy);
                }
            mean = sum / static_cast<float>(2 * half + 1);
            cv::Mat1f& best = maps[first + static_cast<size_t>(half)];
            best = cv::max(best, mean);
        }
    }
    for (size_t i = first; i < maps.size(); ++i)
        maps[i] -= windowMean;
}

// Minus the most negative Hessian eigenvalue (large on a bright line), scale-normalised.
cv::Mat1f hessianLineStrength(const cv::Mat1f& src, double sigma) {
    cv::Mat1f g, dxx, dyy, dxy;
    cv::GaussianBlur(src, g, {0, 0}, sigma);
    const double norm = sigma * sigma;
    cv::Sobel(g, dxx, CV_32F, 2, 0, 3, norm);
    cv::Sobel(g, dyy, CV_32F, 0, 2, 3, norm);
    cv::Sobel(g, dxy, CV_32F, 1, 1, 3, norm);
    cv::Mat1f out(src.size());
    for (int y = 0; y < src.rows; ++y)
        for (int x = 0; x < src.cols; ++x) {
            const float a = dxx(y, x), b = dyy(y, x), c = dxy(y, x);
            const float root = std::sqrt((a - b) * (a - b) + 4.0F * c * c);
            out(y, x) = -0.5F * (a + b - root);
        }
    return out;
}

// Wavelet planes 1..kIuwtPlanes, each by the segmenter's own IUWT (a plane is the band
// first = last = j).
void iuwtPlanes(const cv::Mat1f& src, std::vector<cv::Mat1f>& maps) {
    Iuwt iuwt;
    for (int j = 1; j <= kIuwtPlanes; ++j) {
        IuwtParams band;
        band.firstLevel = band.lastLevel = j;
        cv::Mat1f plane(src.size());
        iuwt.compute(src, band, plane);
        maps.push_back(plane);
    }
}

} // namespace

const std::vector<std::string>& PixelFeatures::names() {
    static const std::vector<std::string> kNames = [] {
        std::vector<std::string> n{"intensity"};
        for (double s : kGaborScales)
            n.push_back("gabor_" + std::to_string(static_cast<int>(s)));
        for (int l = 1; l <= kLineWindow; l += 2)
            n.push_back("line_" + std::to_string(l));
        for (double s : kHessianScales)
            n.push_back("hessian_" + std::to_string(static_cast<int>(s * 10)) + "_tenths");
        for (int j = 1; j <= kIuwtPlanes; ++j)
            n.push_back("iuwt_" + std::to_string(j));
        n.insert(n.end(), {"ias_soft", "ias_mask", "ias_edge_distance"});
        return n;
    }();
    return kNames;
}

Status PixelFeatures::compute(const cv::Mat& image, const cv::Mat1b& fov, const cv::Mat1f& iasSoft,
                              const cv::Mat1b& iasMask, bool darkVessels,
                              std::vector<cv::Mat1f>& maps) {
    if (image.empty() || image.channels() != 1 ||
        (image.depth() != CV_8U && image.depth() != CV_16U && image.depth() != CV_32F))
        return Error::badInput("pixel features: the image must be one 8-, 16-bit or float channel");
    for (const cv::Mat* m :
         {static_cast<const cv::Mat*>(&fov), static_cast<const cv::Mat*>(&iasSoft),
          static_cast<const cv::Mat*>(&iasMask)})
        if (m->size() != image.size())
            return Error::badInput("pixel features: the FOV and the IAS maps must have the "
                                   "image's size");
    if (cv::countNonZero(fov) == 0)
        return Error::badInput("pixel features: the FOV is empty");

    cv::Mat1f bright;
    image.convertTo(bright, CV_32F, darkVessels ? -1.0 : 1.0); // vessels bright from here on
    {
        cv::Mat_<uint16_t> distance;
        std::vector<int> order;
        kernels::fillOutsideMask(bright, fov, kExtendRings, distance, order);
    }

    maps.clear();
    cv::Mat1f background;
    cv::blur(bright, background, {kBackgroundPx, kBackgroundPx});
    maps.push_back(bright - background);
    for (double s : kGaborScales)
        maps.push_back(maxOver(bright, gaborKernels(s)));
    lineResponses(bright, maps);
    for (double s : kHessianScales)
        maps.push_back(hessianLineStrength(bright, s));
    iuwtPlanes(bright, maps);

    maps.push_back(iasSoft.clone());
    cv::Mat1f mask;
    iasMask.convertTo(mask, CV_32F, 1.0 / 255.0);
    maps.push_back(mask);
    const cv::Mat1b inside = iasMask != 0;
    const cv::Mat1b outside = iasMask == 0;
    cv::Mat1f toMask, toEdge;
    cv::distanceTransform(outside, toMask, cv::DIST_L2, 3); // outside: distance to the mask
    cv::distanceTransform(inside, toEdge, cv::DIST_L2, 3);  // inside: distance to its edge
    cv::min(toMask, kEdgeDistanceClampPx, toMask);
    cv::min(toEdge, kEdgeDistanceClampPx, toEdge);
    maps.push_back(toEdge - toMask); // positive inside the mask, negative outside

    for (auto& m : maps) {
        cv::Scalar mean, dev;
        cv::meanStdDev(m, mean, dev, fov);
        m = (m - mean[0]) / std::max(dev[0], 1e-6);
    }
    return {};
}

} // namespace vl::segmentation
