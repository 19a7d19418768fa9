// vein_tracker.cpp - see vein_tracker.h.
#include "pipeline/tracking/vein_tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Dense>

namespace vl::tracking {

namespace {

LucasKanadeParams lkParams(const stereo::TrackParams& p) {
    LucasKanadeParams l;
    l.windowRadius = p.windowRadius;
    l.iterations = p.iterations;
    l.epsilonPx = p.epsilonPx;
    return l;
}

} // namespace

VeinTracker::VeinTracker(const stereo::StereoGeometry& geometry, const stereo::TrackParams& params)
    : geometry_(&geometry)
    , params_(params)
    , triangulator_(geometry, 2)
    , lk_(lkParams(params)) {
    pairs_.reserve(static_cast<size_t>(std::max(1, params.maxPairs)));
}

void VeinTracker::setParams(const stereo::TrackParams& params) {
    params_ = params;
    lk_ = LucasKanade(lkParams(params));
    pairs_.reserve(static_cast<size_t>(std::max(1, params.maxPairs)));
}

void VeinTracker::start(const cv::Mat& left, const cv::Mat& right,
                        std::span<const TrackSeed> seeds) {
    keyPyramids_[0].build(left, params_.levels);
    keyPyramids_[1].build(right, params_.levels);
    pairs_.clear();
    const size_t want = static_cast<size_t>(std::max(1, params_.maxPairs));
    const double step = seeds.size() > want ? static_cast<double>(seeds.size()) / want : 1.0;
    for (double k = 0; k < static_cast<double>(seeds.size()) && pairs_.size() < want; k += step) {
        const TrackSeed& s = seeds[static_cast<size_t>(k)];
        pairs_.push_back({s.left, s.right, s.point, s.point, false});
    }
    initial_ = static_cast<int>(pairs_.size());
    depths_.reserve(pairs_.size());
    frames_ = 0;
    last_ = {};
    keyMotion_ = {};
    active_ = initial_ >= params_.minPairs;
}

void VeinTracker::expectShift(cv::Point2d leftShiftPx) {
    if (!active_ || pairs_.empty())
        return;
    depths_.clear();
    for (const Pair& p : pairs_)
        depths_.push_back(last_.apply(p.start)[2]);
    const auto mid = depths_.begin() + static_cast<long>(depths_.size() / 2);
    std::nth_element(depths_.begin(), mid, depths_.end());
    const geometry::CameraModel& cam = geometry_->rig().left;
    const geometry::RigidTransform shift{
        cv::Matx33d::eye(),
        cv::Vec3d(leftShiftPx.x * *mid / cam.fx(), leftShiftPx.y * *mid / cam.fy(), 0)};
    last_ = shift.after(last_);
}

bool VeinTracker::predict(const cv::Vec3d& pointLeft, cv::Point2f& left, cv::Point2f& right) const {
    cv::Point2d rl, rr;
    if (!geometry_->projectRectified(stereo::Side::Left, pointLeft, rl) ||
        !geometry_->projectRectified(stereo::Side::Right, pointLeft, rr))
        return false;
    left = cv::Point2f(geometry_->rectifiedToPixel(stereo::Side::Left, rl));
    right = cv::Point2f(geometry_->rectifiedToPixel(stereo::Side::Right, rr));
    return std::isfinite(left.x) && std::isfinite(left.y) && std::isfinite(right.x) &&
           std::isfinite(right.y);
}

bool VeinTracker::fitMotion(geometry::RigidTransform& motion, int& used) {
    // Kabsch on this frame's measured pairs (key frame -> current), then again without the pairs
    // it leaves further than maxResidualMm.
    for (int round = 0; round < 3; ++round) {
        Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
        int n = 0;
        for (const Pair& p : pairs_)
            if (p.measured) {
                ca += Eigen::Vector3d(p.start[0], p.start[1], p.start[2]);
                cb += Eigen::Vector3d(p.current[0], p.current[1], p.current[2]);
                ++n;
            }
        if (n < std::max(3, params_.minPairs))
            return false;
        ca /= n;
        cb /= n;
        Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
        for (const Pair& p : pairs_)
            if (p.measured)
                S += (Eigen::Vector3d(p.current[0], p.current[1], p.current[2]) - cb) *
                     (Eigen::Vector3d(p.start[0], p.start[1], p.start[2]) - ca).transpose();
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
        Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
        if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0)
            D(2, 2) = -1;
        const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
        const Eigen::Vector3d t = cb - R * ca;
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c)
                motion.R(r, c) = R(r, c);
            motion.t[r] = t[r];
        }
        int dropped = 0;
        for (Pair& p : pairs_)
            if (p.measured && cv::norm(motion.apply(p.start) - p.current) > params_.maxResidualMm) {
                p.measured = false;
                ++dropped;
            }
        used = n - dropped;
        if (dropped == 0)
            return true;
    }
    return used >= params_.minPairs;
}

Status VeinTracker::track(const cv::Mat& left, const cv::Mat& right,
                          geometry::RigidTransform& motion, TrackStats& stats) {
    const auto t0 = std::chrono::steady_clock::now();
    stats = {};
    if (!active_)
        return Error::failed("tracker: not started from a reconstruction");
    if (left.type() != CV_8UC1 || right.type() != CV_8UC1 || left.size() != right.size())
        return Error::badInput("tracker: two CV_8UC1 frames of one size expected");
    pyramids_[0].build(left, params_.levels);
    pyramids_[1].build(right, params_.levels);
    ++frames_;
    for (Pair& p : pairs_) {
        p.measured = false;
        ++stats.pairs;
        // Measured against the key frame, not the last one, so that no error piles up from
        // frame to frame; the search starts where the last frame's motion puts the point (the
        // hand moves a few pixels between frames, which the pyramid covers).
        cv::Point2f guessLeft, guessRight, nl, nr;
        if (!predict(last_.apply(p.start), guessLeft, guessRight) ||
            !lk_.track(keyPyramids_[0], pyramids_[0], p.keyLeft, guessLeft, nl) ||
            !lk_.track(keyPyramids_[1], pyramids_[1], p.keyRight, guessRight, nr)) {
            ++stats.lost;
            continue;
        }
        cv::Point2d nln, nrn;
        const cv::Point2d rl = geometry_->rectify(stereo::Side::Left, nl, &nln);
        const cv::Point2d rr = geometry_->rectify(stereo::Side::Right, nr, &nrn);
        if (std::abs(rl.y - rr.y) > params_.maxEpipolarPx || rl.x - rr.x <= 0) {
            ++stats.offEpipolar;
            continue;
        }
        const stereo::Triangulation t = triangulator_.triangulate(nln, nrn, nl, nr);
        if (!t.valid) {
            ++stats.offEpipolar;
            continue;
        }
        p.current = t.point;
        p.measured = true;
    }
    int used = 0;
    const int beforeFit = stats.pairs - stats.lost - stats.offEpipolar;
    const bool fitted = fitMotion(motion, used);
    stats.offMotion = std::max(0, beforeFit - used);
    stats.survivors = used;
    if (fitted) {
        double ss = 0;
        cv::Vec3d ca(0, 0, 0), cb(0, 0, 0);
        for (const Pair& p : pairs_)
            if (p.measured) {
                const cv::Vec3d e = motion.apply(p.start) - p.current;
                ss += e.dot(e);
                ca += p.start;
                cb += p.current;
            }
        stats.residualMm = used > 0 ? std::sqrt(ss / used) : 0;
        stats.motionMm = used > 0 ? cv::norm(cb - ca) / used : 0;
    }
    stats.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const bool enough =
        fitted && used >= params_.minPairs && used >= params_.minSurvivingShare * initial_;
    if (!enough) {
        active_ = false;
        return Error::failed("tracker: " + std::to_string(used) + " of " +
                             std::to_string(initial_) + " pairs still move with the hand");
    }
    last_ = motion;
    motion = motion.after(keyMotion_); // from the start() frame
    if (used < params_.rekeyShare * initial_)
        rekey();
    return {};
}

void VeinTracker::rekey() {
    // This frame becomes the key: its pixels are where the motion puts the pairs (on the veins
    // to the motion's accuracy), so the pairs LK had lost come back, and the appearance the next
    // frames are compared with is the hand's as it is now.
    std::swap(keyPyramids_[0], pyramids_[0]);
    std::swap(keyPyramids_[1], pyramids_[1]);
    for (Pair& p : pairs_) {
        p.start = last_.apply(p.start);
        if (!predict(p.start, p.keyLeft, p.keyRight))
            p.keyLeft = p.keyRight = {-1e6f, -1e6f}; // out of view: LK fails on it from now on
    }
    keyMotion_ = last_.after(keyMotion_);
    last_ = {};
}

} // namespace vl::tracking
