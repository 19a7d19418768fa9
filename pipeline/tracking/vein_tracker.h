// vein_tracker.h - follows the last full reconstruction through the frames that cannot afford
// one (seed 001: "pairwise vessel feature points are tracked between every frame using
// Lucas-Kanade pyramidal optical flow; pairs are discarded if either point deviates from the
// epipolar line beyond a minimum tolerance").
//
// start() takes matched pairs (a left and a right centreline point of the same 3D vein point)
// with the stereo frame they came from, which becomes the key frame. Each track() finds every
// pair in the new frame in both views (pyramidal LK from the key frame, the search begun where
// the last frame's motion puts it), leaves out the pairs off their epipolar line, triangulates
// the rest, and fits one rigid motion to them (key frame -> this one), leaving out the pairs it
// does not explain. Each frame is measured against the key frame, so nothing piles up from
// frame to frame (chained frame to frame, the pairs slid along their veins and the hand was lost
// after a third of a second; tests/stereo/track_eval.cpp), and a pair left out of one frame is
// tried again in the next. Once fewer than TrackParams::rekeyShare of the pairs fit, the frame
// becomes the new key (the pairs where the motion puts them): the further the hand moves from
// the key, the more its appearance changes. The hand is rigid over seconds; one motion for all
// pairs also overcomes the aperture problem of a single vein point (LK slides along a straight
// vein; the pairs of differently oriented veins pin the motion down). The reconstruction is then
// moved by the motion from its own frame.
//
// Buffers sized at start(): track() allocates nothing.
#pragma once

#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/stereo/stereo_geometry.h"
#include "pipeline/stereo/stereo_params.h"
#include "pipeline/stereo/triangulator.h"
#include "pipeline/tracking/image_pyramid.h"
#include "pipeline/tracking/lucas_kanade.h"

namespace vl::tracking {

struct TrackSeed {
    cv::Point2f left, right; // input pixels
    cv::Vec3d point;         // left camera frame, mm (triangulated from left and right)
};

struct TrackStats {
    int pairs = 0; // followed
    int lost = 0;  // LK failed in a view this frame
    int offEpipolar = 0;
    int offMotion = 0;     // not explained by the rigid motion
    int survivors = 0;     // the motion rests on these
    double residualMm = 0; // RMS of the survivors about the motion
    double motionMm = 0;   // displacement of the pairs' centroid since the key frame
    double ms = 0;
};

class VeinTracker {
public:
    VeinTracker(const stereo::StereoGeometry& geometry, const stereo::TrackParams& params);

    void setParams(const stereo::TrackParams& params);
    // Starts from a full reconstruction: its frames (CV_8UC1) and its pairs (subsampled to
    // params.maxPairs evenly).
    void start(const cv::Mat& left, const cv::Mat& right, std::span<const TrackSeed> seeds);
    void stop() { active_ = false; }
    [[nodiscard]] bool active() const { return active_; }
    [[nodiscard]] int framesSinceStart() const { return frames_; }

    // The hand is known to have moved by `leftShiftPx` in the left view since the last frame
    // tracked (the key frame before the first) - a jump the tracker did not see, such as the
    // frames between a skin scan and its decoding: the next search starts from the translation
    // parallel to the image that moves the pairs' median depth by that shift.
    void expectShift(cv::Point2d leftShiftPx);
    // Follows the pairs into the new frames. On success `motion` is the rigid motion from the
    // start() frame to this one (left camera frame). Fails (ErrorKind::Failed, and the tracker
    // stops) when too few pairs survive: the caller needs a full reconstruction.
    Status track(const cv::Mat& left, const cv::Mat& right, geometry::RigidTransform& motion,
                 TrackStats& stats);

private:
    struct Pair {
        cv::Point2f keyLeft, keyRight; // in the key frame
        cv::Vec3d start;               // there (triangulated at start(), moved at a re-key)
        cv::Vec3d current;             // triangulated this frame
        bool measured = false;         // this frame, and explained by the motion
    };
    bool fitMotion(geometry::RigidTransform& motion, int& used);
    // A left-frame point's pixels in both views; false behind either camera.
    bool predict(const cv::Vec3d& pointLeft, cv::Point2f& left, cv::Point2f& right) const;
    // The newest frame becomes the key frame (after a successful track()).
    void rekey();

    const stereo::StereoGeometry* geometry_;
    stereo::TrackParams params_;
    stereo::Triangulator triangulator_;
    LucasKanade lk_;
    ImagePyramid keyPyramids_[2]; // the key frame [view]
    ImagePyramid pyramids_[2];    // the newest frame [view]
    std::vector<Pair> pairs_;
    std::vector<double> depths_; // expectShift()'s scratch
    int initial_ = 0;
    int frames_ = 0;
    bool active_ = false;
    geometry::RigidTransform last_;      // key frame -> the last tracked frame
    geometry::RigidTransform keyMotion_; // start() frame -> key frame
};

} // namespace vl::tracking
