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
    current_ = 0;
    pyramids_[0][0].build(left, params_.levels);
    pyramids_[0][1].build(right, params_.levels);
    pairs_.clear();
    const size_t want = static_cast<size_t>(std::max(1, params_.maxPairs));
    const double step = seeds.size() > want ? static_cast<double>(seeds.size()) / want : 1.0;
    for (double k = 0; k < static_cast<double>(seeds.size()) && pairs_.size() < want; k += step) {
        const TrackSeed& s = seeds[static_cast<size_t>(k)];
        pairs_.push_back({s.left, s.right, s.point, s.point, true});
    }
    initial_ = static_cast<int>(pairs_.size());
    frames_ = 0;
    last_ = {};
    active_ = initial_ >= params_.minPairs;
}

bool VeinTracker::fitMotion(geometry::RigidTransform& motion, int& used) {
    // Kabsch on the living pairs (start -> current), then again without the pairs it leaves
    // further than maxResidualMm.
    for (int round = 0; round < 3; ++round) {
        Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
        int n = 0;
        for (const Pair& p : pairs_)
            if (p.alive) {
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
            if (p.alive)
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
            if (p.alive && cv::norm(motion.apply(p.start) - p.current) > params_.maxResidualMm) {
                p.alive = false;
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
    const int prev = current_, next = 1 - current_;
    pyramids_[next][0].build(left, params_.levels);
    pyramids_[next][1].build(right, params_.levels);
    current_ = next;
    ++frames_;
    for (Pair& p : pairs_) {
        if (!p.alive)
            continue;
        ++stats.pairs;
        // Frame to frame the hand moves a few pixels at most: the pyramid covers that from the
        // last position.
        cv::Point2f nl, nr;
        if (!lk_.track(pyramids_[prev][0], pyramids_[next][0], p.left, p.left, nl) ||
            !lk_.track(pyramids_[prev][1], pyramids_[next][1], p.right, p.right, nr)) {
            p.alive = false;
            ++stats.lost;
            continue;
        }
        cv::Point2d nln, nrn;
        const cv::Point2d rl = geometry_->rectify(stereo::Side::Left, nl, &nln);
        const cv::Point2d rr = geometry_->rectify(stereo::Side::Right, nr, &nrn);
        if (std::abs(rl.y - rr.y) > params_.maxEpipolarPx || rl.x - rr.x <= 0) {
            p.alive = false;
            ++stats.offEpipolar;
            continue;
        }
        const stereo::Triangulation t = triangulator_.triangulate(nln, nrn, nl, nr);
        if (!t.valid) {
            p.alive = false;
            ++stats.offEpipolar;
            continue;
        }
        p.left = nl;
        p.right = nr;
        p.current = t.point;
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
            if (p.alive) {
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
                             std::to_string(initial_) + " pairs left on their epipolar lines");
    }
    last_ = motion;
    return {};
}

} // namespace vl::tracking
