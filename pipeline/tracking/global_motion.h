// global_motion.h - how far the hand moved between two frames: a global translation by
// Lucas-Kanade on a strongly downsampled copy, plus how much of the view the hand covers.
//
// The scheduler needs "has the hand been still for still_ms" and "did it move during the
// scan"; a sub-pixel global shift at 1/8 resolution answers both for a few tens of
// microseconds per frame, with buffers allocated once.
#pragma once

#include <opencv2/core.hpp>

namespace vl::tracking {

struct GlobalMotion {
    cv::Point2d shiftPx;       // translation from the reference to the frame, full-res pixels
    double magnitudePx = 0.0;  // |shiftPx|
    double handFraction = 0.0; // share of the view brighter than the dark background
    bool valid = false;        // enough textured hand pixels to measure
};

struct GlobalMotionParams {
    int downscale = 8;             // work at 1/downscale resolution
    double backgroundLevel = 40.0; // 8-bit level below which a pixel is background
    int iterations = 4;
    int minPixels = 200; // textured hand pixels needed for a measurement
};

class GlobalMotionEstimator {
public:
    GlobalMotionEstimator(cv::Size frameSize, const GlobalMotionParams& params = {});

    // The motion from the previous frame given to update() to this one.
    GlobalMotion update(const cv::Mat& gray8);
    // The motion between two frames (does not touch update()'s reference).
    GlobalMotion compare(const cv::Mat& reference, const cv::Mat& frame);
    // Makes the stored reference a copy of `gray8` (e.g. the first white frame of a scan).
    void setReference(const cv::Mat& gray8);
    GlobalMotion compareToReference(const cv::Mat& gray8);
    void reset() { hasPrevious_ = false; }

private:
    void shrink(const cv::Mat& gray8, cv::Mat& out) const;
    GlobalMotion estimate(const cv::Mat& ref, const cv::Mat& cur);

    GlobalMotionParams params_;
    cv::Size small_;
    cv::Mat previous_, current_, reference_, scratch_;
    cv::Mat gx_, gy_;
    bool hasPrevious_ = false;
};

} // namespace vl::tracking
