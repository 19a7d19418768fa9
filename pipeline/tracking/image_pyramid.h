// image_pyramid.h - a float image pyramid with gradients, for Lucas-Kanade tracking.
//
// Level 0 is HALF the input resolution (2x2 box average of the 8-bit frame): the veins of a hand
// are 15-40 px wide at full resolution, so nothing is lost for tracking and the pyramid costs a
// quarter. Each further level halves again. Each level keeps its central-difference gradients.
// Buffers are created once for a frame size: rebuilding for frames of that size allocates
// nothing (OpenCV's pyrDown and Sobel allocate internally, hence the hand-written loops).
#pragma once

#include <array>

#include <opencv2/core.hpp>

namespace vl::tracking {

class ImagePyramid {
public:
    static constexpr int kMaxLevels = 5;

    // frame: CV_8UC1. levels: 1..kMaxLevels.
    void build(const cv::Mat& frame, int levels);

    [[nodiscard]] int levels() const { return levels_; }
    [[nodiscard]] const cv::Mat1f& image(int level) const {
        return image_[static_cast<size_t>(level)];
    }
    [[nodiscard]] const cv::Mat1f& gradX(int level) const {
        return gx_[static_cast<size_t>(level)];
    }
    [[nodiscard]] const cv::Mat1f& gradY(int level) const {
        return gy_[static_cast<size_t>(level)];
    }
    // Input pixel -> level pixel (pixel centres at integers in both).
    [[nodiscard]] static cv::Point2f toLevel(cv::Point2f p, int level) {
        const float s = static_cast<float>(2 << level);
        return {(p.x + 0.5f) / s - 0.5f, (p.y + 0.5f) / s - 0.5f};
    }
    [[nodiscard]] static cv::Point2f fromLevel(cv::Point2f p, int level) {
        const float s = static_cast<float>(2 << level);
        return {(p.x + 0.5f) * s - 0.5f, (p.y + 0.5f) * s - 0.5f};
    }

private:
    std::array<cv::Mat1f, kMaxLevels> image_, gx_, gy_;
    int levels_ = 0;
};

} // namespace vl::tracking
