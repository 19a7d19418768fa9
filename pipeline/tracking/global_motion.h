// global_motion.h - how far the hand moved between two frames: a global translation by
// Lucas-Kanade on a strongly downsampled copy, plus how much of the view the hand covers.
//
// The scheduler needs "has the hand been still for still_ms" and "did it move during the
// scan"; a sub-pixel global shift at 1/8 resolution answers both in about 0.7 ms per
// measurement (BM_GlobalMotion; most of it the shrinking), with buffers allocated once.
//
// The 2D overlay that follows the hand through its scanned skin and the tracker's first guess
// for a skin that arrives late read the shift's size and direction over tens of pixels too.
// One level of Lucas-Kanade reaches only as far as the texture at 1/8 is smooth, and four steps
// from zero fall short of a brisk move; so the shift is first measured at half that resolution
// and refined from there, and the result says whether the refinement converged.
#pragma once

#include <opencv2/core.hpp>

namespace vl::tracking {

struct GlobalMotion {
    cv::Point2d shiftPx;       // translation from the reference to the frame, full-res pixels
    double magnitudePx = 0.0;  // |shiftPx|
    double handFraction = 0.0; // share of the view brighter than the dark background
    bool valid = false;        // enough textured hand pixels to measure
    // The last step at the working resolution was below a hundredth of a pixel: the shift is a
    // measurement, not a step towards one (as for a move beyond the coarse level's reach).
    // Only meaningful when valid.
    bool converged = false;
    // How much of the frame the shift leaves unexplained: the spread (about its mean, so a
    // change of the light's level does not count) of the difference between the shifted frame
    // and the reference over the textured hand pixels, over the reference's own spread there
    // (0: the frame is the reference moved; about 1.4 for unrelated texture). A turn, a lift or a
    // change of shape leaves more than a translation does.
    double residual = 0.0;

    // A measured translation that explains the frame: converged, and no more left over than
    // `maxResidual` (kMaxTranslationResidual below, usually).
    [[nodiscard]] bool explains(double maxResidual) const {
        return valid && converged && residual <= maxResidual;
    }
};

// The most a translation may leave unexplained (GlobalMotion::residual) for a frame to count as
// its reference moved: a resting hand leaves under 0.03, a trembling one under 0.08, a hand moved
// 12 mm under 0.40; a wrong shift 0.5-1.2, a 10-degree turn about 1.2 (docs/stereo.md, "The
// global shift").
inline constexpr double kMaxTranslationResidual = 0.5;

struct GlobalMotionParams {
    int downscale = 8;             // work at 1/downscale resolution
    double backgroundLevel = 40.0; // 8-bit level below which a pixel is background
    int iterations = 8;            // Gauss-Newton steps per level, at most
    int minPixels = 200;           // textured hand pixels needed for a measurement (at 1/downscale)
    bool coarseLevel = true;       // measure at 1/(2 downscale) first (false: one level from zero)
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
    // One level's Gauss-Newton from `start` (that level's pixels); what it reached.
    struct LevelResult {
        cv::Point2d shift;
        bool measured = false;  // enough textured pixels and a well-posed system
        bool converged = false; // the last step under kConvergedStepPx
        double residual = 0.0;  // GlobalMotion::residual at the shift before the last step
    };
    static constexpr double kConvergedStepPx = 0.01;

    void shrink(const cv::Mat& gray8, cv::Mat& out) const;
    GlobalMotion estimate(const cv::Mat& ref, const cv::Mat& cur);
    LevelResult refine(const cv::Mat& ref, const cv::Mat& cur, cv::Mat& gradX, cv::Mat& gradY,
                       cv::Point2d start, int minPixels) const;

    GlobalMotionParams params_;
    cv::Size small_, coarse_;
    cv::Mat previous_, current_, reference_, scratch_;
    cv::Mat gx_, gy_;
    cv::Mat coarseRef_, coarseCur_, coarseGx_, coarseGy_; // the level at half of small_
    bool hasPrevious_ = false;
};

} // namespace vl::tracking
