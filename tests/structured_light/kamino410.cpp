// kamino410.cpp
#include "tests/structured_light/kamino410.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgcodecs.hpp>

namespace vl::test {

Expected<KaminoCapture> loadKaminoCapture(const std::filesystem::path& dataSet, int capture) {
    KaminoCapture c;
    c.scheme = structured_light::OpenCvGrayCode::forProjector({1024, 768});
    for (int i = 0; i < c.scheme.patternCount(); ++i) {
        char name[64];
        std::snprintf(name, sizeof name, "capture_%d/graycode_%02d.png", capture, i);
        const auto path = dataSet / name;
        cv::Mat img = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
        if (img.empty())
            return Error::badInput(path.string() + ": cannot be read");
        c.openCvOrder.push_back(img);
    }
    auto ordered = c.scheme.toLayoutOrder(c.openCvOrder);
    if (!ordered)
        return ordered.error();
    c.layoutOrder = *ordered;
    return c;
}

cv::Mat kaminoLitMask(const KaminoCapture& capture, int blackThreshold) {
    cv::Mat diff;
    cv::absdiff(capture.layoutOrder[0], capture.layoutOrder[1], diff);
    return diff > blackThreshold;
}

cv::Ptr<cv::structured_light::GrayCodePattern> kaminoOpenCvPattern(int whiteThreshold,
                                                                   int blackThreshold) {
    auto p = cv::structured_light::GrayCodePattern::create(1024, 768);
    p->setWhiteThreshold(static_cast<size_t>(whiteThreshold));
    p->setBlackThreshold(static_cast<size_t>(blackThreshold));
    return p;
}

void decodeWithOpenCv(const KaminoCapture& capture, const cv::Mat& lit,
                      cv::structured_light::GrayCodePattern& pattern, OpenCvDecoded& out) {
    const std::vector<cv::Mat> patterns(capture.openCvOrder.begin(), capture.openCvOrder.end() - 2);
    out.u.create(lit.size(), CV_32F);
    out.v.create(lit.size(), CV_32F);
    out.u.setTo(std::numeric_limits<float>::quiet_NaN());
    out.v.setTo(std::numeric_limits<float>::quiet_NaN());
    out.decoded = 0;
    for (int y = 0; y < lit.rows; ++y)
        for (int x = 0; x < lit.cols; ++x) {
            if (!lit.at<uint8_t>(y, x))
                continue;
            cv::Point p;
            if (pattern.getProjPixel(patterns, x, y, p)) // true = error (sic)
                continue;
            out.u.at<float>(y, x) = static_cast<float>(p.x);
            out.v.at<float>(y, x) = static_cast<float>(p.y);
            ++out.decoded;
        }
}

Consistency localConsistency(const cv::Mat& u, const cv::Mat& v, const cv::Mat& mask,
                             double tolerancePx) {
    Consistency c;
    std::array<float, 25> nu{}, nv{};
    for (int y = 2; y + 2 < u.rows; ++y)
        for (int x = 2; x + 2 < u.cols; ++x) {
            const float pu = u.at<float>(y, x), pv = v.at<float>(y, x);
            if (!(pu == pu) || (!mask.empty() && !mask.at<uint8_t>(y, x)))
                continue;
            int n = 0;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx) {
                    const float qu = u.at<float>(y + dy, x + dx);
                    if ((dx || dy) && qu == qu) {
                        nu[static_cast<size_t>(n)] = qu;
                        nv[static_cast<size_t>(n)] = v.at<float>(y + dy, x + dx);
                        ++n;
                    }
                }
            if (n < 12)
                continue;
            ++c.judged;
            const auto mid = static_cast<long>(n / 2);
            std::nth_element(nu.begin(), nu.begin() + mid, nu.begin() + n);
            std::nth_element(nv.begin(), nv.begin() + mid, nv.begin() + n);
            if (std::abs(pu - nu[static_cast<size_t>(mid)]) <= tolerancePx &&
                std::abs(pv - nv[static_cast<size_t>(mid)]) <= tolerancePx)
                ++c.consistent;
        }
    return c;
}

} // namespace vl::test
