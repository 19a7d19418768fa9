// vein_reconstructor.h - the per-frame 3D vein API: the two views' centreline graphs (and
// frames) in, 3D veins with radius and depth out; what the daemon's worker and
// `veinlight process` call for every stereo pair.
//
//   VeinReconstructor recon(rig, params);            // once per calibration (allocates)
//   recon.setSkin(model);                            // after each skin scan (or nullptr)
//   ... per stereo pair:
//   if (recon.plan(budgetMs) == FrameMode::Full) {
//       segment both views (two Segmenters, on two threads)
//       recon.reconstruct({&leftGraph, &rightGraph, &leftImage, &rightImage, segMs}, frame);
//   } else {
//       recon.track(leftImage, rightImage, frame);   // fails -> reconstruct, or the 2D overlay
//   }
//   projector.draw(frame.veins, projectorFrame);     // render/vein_projection.h
//
// A full reconstruction: the initial transfer (cached per calibration/scan, transfer_prior.h)
// -> centreline matching with its refinements and segment-level screening
// (centerline_matcher.h) -> triangulation of every matched pair (DLT + Gauss-Newton,
// triangulator.h) -> one smoothing spline per matched run with its radius (vein_fitter.h) ->
// depth below the skin of every sample (SkinModel::skinAbove) -> pairs handed to the tracker.
// A tracked frame moves the last full reconstruction by the rigid motion the tracker measures.
//
// Degradation (plan): full while the measured cost of a full frame (the caller's segmentation
// time plus this object's) fits the budget, else track the last reconstruction, for at most
// TrackParams::maxTrackedFrames frames; full again when tracking fails.
//
// All buffers are members, grown on the first frames: a steady stream of frames allocates
// nothing (tests/stereo/allocation_test.cpp). Not thread-safe; one per stereo stream.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/segmentation/centerline_graph.h"
#include "pipeline/stereo/centerline_matcher.h"
#include "pipeline/stereo/stereo_geometry.h"
#include "pipeline/stereo/stereo_params.h"
#include "pipeline/stereo/transfer_model.h"
#include "pipeline/stereo/triangulator.h"
#include "pipeline/stereo/vein_fitter.h"
#include "pipeline/stereo/vein_set.h"
#include "pipeline/structured_light/skin_model.h"
#include "pipeline/tracking/vein_tracker.h"

namespace vl::stereo {

// One stereo pair as the reconstructor takes it. Graphs in input pixels (the Segmenter's).
struct StereoFrame {
    const segmentation::CenterlineGraph* left = nullptr;
    const segmentation::CenterlineGraph* right = nullptr;
    // The NIR frames (CV_8UC1), to track from; null = no tracking from this reconstruction.
    const cv::Mat* leftImage = nullptr;
    const cv::Mat* rightImage = nullptr;
    // What the caller spent segmenting the pair (wall time), for the budget.
    double segmentationMs = 0;
    // False when the hand has moved since the skin scan: no depth gate, no depths this frame.
    bool skinMatchesHand = true;
};

enum class FrameMode { Full, Tracked };
[[nodiscard]] const char* frameModeName(FrameMode mode);

struct ReconstructionTiming {
    double segmentationMs = 0; // as given by the caller
    double matchingMs = 0;     // skin ranges, candidates, screening, refinements
    double triangulationMs = 0;
    double fittingMs = 0; // splines, radius
    double depthMs = 0;   // depth below the skin
    double trackingMs = 0;
    [[nodiscard]] double reconstructionMs() const { return triangulationMs + fittingMs + depthMs; }
};

struct ReconstructionReport {
    FrameMode mode = FrameMode::Full;
    MatchStats match;
    tracking::TrackStats track;
    ReconstructionTiming timing;
    int pairs = 0;         // measured matches that went into the veins (inliers)
    int shallowVeins = 0;  // fitted veins dropped as lying on the skin (FitParams::minVeinDepthMm)
    int trackedFrames = 0; // since the last full reconstruction
};

// The output of one frame; keep one per worker and pass it every frame (no allocation).
struct VeinFrame {
    VeinSet veins;
    // What the left view sees and the right view supports but no stereo match measured
    // (MatchResult::unmeasured), placed at the frame's vein depth along the left rays: drawn
    // where it lies on the skin, without a depth (depthMm NaN, hasDepth false), and no part of
    // the 3D veins.
    VeinSet unmeasured;
    ReconstructionReport report;
};

class VeinReconstructor {
public:
    explicit VeinReconstructor(const geometry::Rig& rig, const StereoParams& params = {});

    void setParams(const StereoParams& params);
    [[nodiscard]] const StereoParams& params() const { return params_; }
    // The skin model depths are measured against, and the prior is built from (null = none).
    // Not per frame: builds the prior (allocates).
    void setSkin(std::shared_ptr<const structured_light::SkinModel> skin);
    [[nodiscard]] bool hasSkin() const { return skin_ != nullptr; }

    // Full or tracked for the next frame, given the wall time the worker has for it.
    [[nodiscard]] FrameMode plan(double budgetMs) const;
    // Whether the last full reconstruction can still be tracked once the hand has moved off its
    // skin scan (no full one can be made then): the tracker follows it and has done so for
    // fewer than TrackParams::maxFramesOffScan frames.
    [[nodiscard]] bool canFollowOffScan() const;
    // The measured cost of a full frame so far (segmentation included), ms; 0 before the first.
    [[nodiscard]] double fullFrameMs() const { return fullMs_; }

    // A full reconstruction. Bad input: a graph missing or of the wrong image size.
    Status reconstruct(const StereoFrame& frame, VeinFrame& out);
    // The last full reconstruction moved to these frames. Fails when there is none to track or
    // the tracker lost it (out.veins is then empty): reconstruct, or fall back.
    Status track(const cv::Mat& left, const cv::Mat& right, VeinFrame& out);
    // The next track() starts its search this far (left view, px) beyond the last frame's
    // motion: for a jump the tracker did not see (tracking::VeinTracker::expectShift).
    void expectShift(cv::Point2d leftShiftPx) { tracker_.expectShift(leftShiftPx); }

    // Details of the last full reconstruction, index-aligned with matches().matches.
    [[nodiscard]] const MatchResult& matches() const { return match_; }
    [[nodiscard]] std::span<const cv::Vec3d> triangulated() const { return points_; }
    [[nodiscard]] std::span<const cv::Vec3d> fitted() const { return fitted_; }
    [[nodiscard]] std::span<const uint8_t> inliers() const { return inlier_; }
    [[nodiscard]] std::span<const int32_t> veinOfMatch() const { return veinOf_; }
    [[nodiscard]] const TransferModel& prior() const { return prior_; }
    [[nodiscard]] const StereoGeometry& geometry() const { return *geometry_; }

private:
    void computeDepths(VeinSet& veins, bool useSkin) const;
    // MatchResult::unmeasured's runs, fitted like the measured ones, into `out` (no depths).
    void fitUnmeasured(VeinSet& out);
    // Drops the veins whose median depth is less than FitParams::minVeinDepthMm, with their
    // matches (no longer inliers, so not tracked either); returns how many.
    int dropShallowVeins(VeinSet& veins);
    // The median move of the depth prior (along the skin normal) over a fitted vein's inlier
    // matches, mm.
    [[nodiscard]] double priorShiftOf(size_t vein);

    StereoParams params_;
    std::unique_ptr<StereoGeometry> geometry_; // stable address for the parts below
    CenterlineMatcher matcher_;
    Triangulator triangulator_;
    VeinFitter fitter_;
    tracking::VeinTracker tracker_;
    std::shared_ptr<const structured_light::SkinModel> skin_;
    TransferModel prior_;

    MatchResult match_;
    std::vector<float> skinRange_, skinDisparity_, skinFacing_;
    std::vector<uint8_t> excluded_;
    std::vector<cv::Vec3d> points_, fitted_;
    std::vector<uint8_t> valid_, inlier_;
    std::vector<int32_t> veinOf_;
    std::vector<int32_t> keptIndex_; // per vein: its index after dropShallowVeins, -1 dropped
    std::vector<float> veinDepths_;  // one vein's depths, for their median
    std::vector<float> veinShifts_;  // one vein's depth-prior moves, for their median
    std::vector<tracking::TrackSeed> seeds_;
    std::vector<cv::Vec3d> unmeasuredPoints_, unmeasuredFitted_;
    std::vector<uint8_t> unmeasuredValid_, unmeasuredInlier_;
    VeinSet last_, lastUnmeasured_; // the last full reconstruction, for tracked frames
    bool haveLast_ = false;
    double fullMs_ = 0; // running estimate of a full frame's cost
    double trackMs_ = 0;
};

} // namespace vl::stereo
