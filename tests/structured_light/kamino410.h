// kamino410.h - the real Gray-code captures of ../shared/data/procam_graycode_kamino410 (a
// chessboard on a wall, OpenCV's GrayCodePattern scheme, 1024x768 projector, 1280x1024 camera),
// and OpenCV's decoder run on them as kamino410's calibrate.py runs it. Shared by the data tests
// and the benchmark.
#pragma once

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/structured_light.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/structured_light/opencv_gray_code.h"

namespace vl::test {

struct KaminoCapture {
    structured_light::OpenCvGrayCode scheme;
    std::vector<cv::Mat> openCvOrder; // 42 images: pattern pairs, white, black
    std::vector<cv::Mat> layoutOrder; // the same images in GrayCodeLayout::patternAt order
};

constexpr int kKaminoCaptures = 3;
// kamino410's README: calibrate.py ... -black_thr 40 -white_thr 5.
constexpr int kKaminoBlackThreshold = 40;
constexpr int kKaminoWhiteThreshold = 5;

Expected<KaminoCapture> loadKaminoCapture(const std::filesystem::path& dataSet, int capture);

// The pixels kamino410 and OpenCV call lit: |white - black| > blackThreshold.
cv::Mat kaminoLitMask(const KaminoCapture& capture, int blackThreshold = kKaminoBlackThreshold);

// OpenCV's decoder: getProjPixel() for every pixel of `lit` (CV_8U). u, v: CV_32F projector
// column and row (integers), NaN where OpenCV reports an error.
struct OpenCvDecoded {
    cv::Mat u, v;
    int decoded = 0;
};
void decodeWithOpenCv(const KaminoCapture& capture, const cv::Mat& lit,
                      cv::structured_light::GrayCodePattern& pattern, OpenCvDecoded& out);
cv::Ptr<cv::structured_light::GrayCodePattern>
kaminoOpenCvPattern(int whiteThreshold = kKaminoWhiteThreshold,
                    int blackThreshold = kKaminoBlackThreshold);

// Decoded pixels (u, v finite) that agree within `tolerancePx` projector pixels with the median
// of the decoded pixels of their 5x5 neighbourhood, where at least 12 neighbours are decoded:
// the scene is a board on a wall, so a correct code varies smoothly and a wrong one stands out.
// Pixels with fewer decoded neighbours are not counted either way (`judged` counts the rest).
struct Consistency {
    int judged = 0;
    int consistent = 0;
};
Consistency localConsistency(const cv::Mat& u, const cv::Mat& v, const cv::Mat& mask,
                             double tolerancePx = 1.5);

} // namespace vl::test
