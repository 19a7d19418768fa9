// corner_detector.cpp
#include "pipeline/calibration/corner_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace vl::calibration {

namespace {

cv::Mat toGray8(const cv::Mat& image) {
    cv::Mat gray = image;
    if (gray.channels() == 3)
        cv::cvtColor(gray, gray, cv::COLOR_BGR2GRAY);
    else if (gray.channels() == 4)
        cv::cvtColor(gray, gray, cv::COLOR_BGRA2GRAY);
    if (gray.depth() != CV_8U) {
        double maxValue = 0;
        cv::minMaxLoc(gray, nullptr, &maxValue);
        cv::Mat out;
        gray.convertTo(out, CV_8U, maxValue > 0 ? 255.0 / maxValue : 1.0);
        gray = out;
    }
    return gray;
}

} // namespace

double minCornerSpacing(const std::vector<cv::Point2f>& corners, const Chessboard& board) {
    double best = std::numeric_limits<double>::infinity();
    if (static_cast<int>(corners.size()) != board.cornerCount())
        return 0.0;
    for (int r = 0; r < board.rows; ++r)
        for (int c = 0; c < board.cols; ++c) {
            const cv::Point2f p = corners[static_cast<size_t>(r * board.cols + c)];
            if (c + 1 < board.cols)
                best =
                    std::min(best, static_cast<double>(cv::norm(
                                       p - corners[static_cast<size_t>(r * board.cols + c + 1)])));
            if (r + 1 < board.rows)
                best = std::min(best,
                                static_cast<double>(cv::norm(
                                    p - corners[static_cast<size_t>((r + 1) * board.cols + c)])));
        }
    return best;
}

std::optional<DetectedCorners> detectChessboard(const cv::Mat& image, const Chessboard& board,
                                                const CornerDetectorParams& params) {
    if (image.empty() || !board.validate())
        return std::nullopt;
    const cv::Mat gray = toGray8(image);
    DetectedCorners out;
    try {
        bool found =
            cv::findChessboardCorners(gray, board.patternSize(), out.corners,
                                      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
        if (found) {
            out.minSpacingPx = minCornerSpacing(out.corners, board);
            out.subPixHalfWindow =
                std::max(1, std::min(params.subPixHalfWindow,
                                     static_cast<int>(std::floor(0.8 * out.minSpacingPx))));
            cv::cornerSubPix(gray, out.corners,
                             cv::Size(out.subPixHalfWindow, out.subPixHalfWindow), cv::Size(-1, -1),
                             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                              params.subPixMaxIterations, params.subPixEpsilon));
        } else if (params.sectorBasedFallback) {
            found = cv::findChessboardCornersSB(
                gray, board.patternSize(), out.corners,
                cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
            out.sectorBased = found;
        }
        if (!found || static_cast<int>(out.corners.size()) != board.cornerCount())
            return std::nullopt;
    } catch (const cv::Exception&) {
        return std::nullopt; // OpenCV rejects some degenerate images; that is "not found" here
    }
    out.minSpacingPx = minCornerSpacing(out.corners, board);
    return out;
}

} // namespace vl::calibration
