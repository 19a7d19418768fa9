// opencv_gray_code.cpp
#include "pipeline/structured_light/opencv_gray_code.h"

#include <string>

namespace vl::structured_light {

namespace {
GrayAxis openCvAxis(int dimension) {
    GrayAxis a;
    a.dimension = dimension;
    a.pixelsPerCode = 1;
    a.codes = dimension;
    while ((1 << a.bits) < dimension)
        ++a.bits;
    a.shift = 0; // OpenCV does not centre the codes
    return a;
}
} // namespace

OpenCvGrayCode OpenCvGrayCode::forProjector(cv::Size projectorSize) {
    return {openCvAxis(projectorSize.width), openCvAxis(projectorSize.height)};
}

Expected<std::vector<cv::Mat>>
OpenCvGrayCode::toLayoutOrder(std::span<const cv::Mat> openCvOrder) const {
    const auto n = static_cast<size_t>(patternCount());
    if (openCvOrder.size() != n)
        return Error::badInput("OpenCV Gray-code sequence: " + std::to_string(openCvOrder.size()) +
                               " images, expected " + std::to_string(n));
    std::vector<cv::Mat> out;
    out.reserve(n);
    out.push_back(openCvOrder[n - 2]); // white
    out.push_back(openCvOrder[n - 1]); // black
    for (size_t i = 0; i + 2 < n; ++i)
        out.push_back(openCvOrder[i]);
    return out;
}

} // namespace vl::structured_light
