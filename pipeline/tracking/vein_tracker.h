// vein_tracker.h - follows the last full reconstruction through the frames that cannot afford
// one (seed 001: "pairwise vessel feature points are tracked between every frame using
// Lucas-Kanade pyramidal optical flow; pairs are discarded if either point deviates from the
// epipolar line beyond a minimum tolerance").
//
// start() takes matched pairs (a left and a right centreline point of the same 3D vein point)
// with the stereo frame they came from. Each track() follows every living pair into the new
// frame in both views (pyramidal LK, frame to frame), drops the pairs that leave their epipolar
// line, triangulates the rest, and fits one rigid motion to them (from the start frame's
// points, so that it does not drift), dropping the pairs it does not explain. The hand is rigid
// over a fraction of a second; one motion for all pairs also overcomes the aperture problem of
// a single vein point (LK slides along a straight vein; the pairs of differently oriented veins
// pin the motion down). The reconstruction is then moved by that motion.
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
    cv::Vec3d point;         // left camera frame, mm (the fitted centreline there)
};

struct TrackStats {
    int pairs = 0; // living before this frame
    int lost = 0;  // LK failed in a view
    int offEpipolar = 0;
    int offMotion = 0; // not explained by the rigid motion
    int survivors = 0;
    double residualMm = 0; // RMS of the survivors about the motion
    double motionMm = 0;   // displacement of the pairs' centroid since start()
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

    // Follows the pairs into the new frames. On success `motion` is the rigid motion from the
    // start frame to this one (left camera frame). Fails (ErrorKind::Failed, and the tracker
    // stops) when too few pairs survive: the caller needs a full reconstruction.
    Status track(const cv::Mat& left, const cv::Mat& right, geometry::RigidTransform& motion,
                 TrackStats& stats);

private:
    struct Pair {
        cv::Point2f left, right;
        cv::Vec3d start;   // at start()
        cv::Vec3d current; // triangulated this frame
        bool alive = true;
    };
    bool fitMotion(geometry::RigidTransform& motion, int& used);

    const stereo::StereoGeometry* geometry_;
    stereo::TrackParams params_;
    stereo::Triangulator triangulator_;
    LucasKanade lk_;
    ImagePyramid pyramids_[2][2]; // [frame parity][view]
    int current_ = 0;
    std::vector<Pair> pairs_;
    int initial_ = 0;
    int frames_ = 0;
    bool active_ = false;
    geometry::RigidTransform last_;
};

} // namespace vl::tracking
