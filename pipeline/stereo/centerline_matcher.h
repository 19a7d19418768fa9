// centerline_matcher.h - centreline matching between the two views (IAS paper, section 3.2).
//
// For each left centreline point, the right candidates are where its epipolar line crosses
// the right centrelines (in rectified pixels the epipolar line is the row y = y_left, so the
// right polylines are bucketed by row). Each candidate is scored by the matching difference
// degree of Eq. 4,
//     D = |p^H - p'| / |cos(v^H, v')|,
// the distance between the transferred left point p^H (TransferModel: the paper's homography)
// and the candidate p', over the cosine between the transferred and the candidate's vein
// directions. Points whose vein runs nearly along its epipolar line are not matched directly
// (their crossing is ill-conditioned); their disparity is interpolated along the branch.
//
// Segment-level screening - the paper's "candidate matching points in the complex regions are
// screened based on the known vascular segments": along each left branch a Viterbi pass picks
// one candidate (or none) per point so that the disparity stays continuous, the right branch
// does not jump between unconnected branches, and short coincidences do not survive (a run must
// be long to pay for its start). A right stretch claimed by two left runs goes to the better
// one. This is what handles crossings and bifurcations (several candidates, continuity picks),
// and veins seen in one view only (every candidate is far or discontinuous: no run).
//
// Rounds: match with the initial transfer and a wide D limit, refit the transfer to the
// matched points (a disparity surface: the epipolar-consistent homography, or its quadratic
// extension), match again with a limit from the refit's residuals.
//
// One matcher per stream of frames: its buffers are reused, a frame allocates nothing once the
// buffers have grown to the busiest frame.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/segmentation/centerline_graph.h"
#include "pipeline/stereo/stereo_geometry.h"
#include "pipeline/stereo/stereo_params.h"
#include "pipeline/stereo/transfer_model.h"

namespace vl::stereo {

struct PointMatch {
    int32_t leftPoint = -1;   // index into the left graph's points
    int32_t rightBranch = -1; // the right branch it lies on (-1: interpolated, no right point)
    float rightParam = 0;     // measured: right graph point index + fraction along the segment
    cv::Point2d leftRect, rightRect;     // rectified pixels (same y)
    cv::Point2f leftPixel, rightPixel;   // input pixels
    float leftArc = 0;                   // along the left branch from its first point, input px
    double disparity = 0;                // leftRect.x - rightRect.x, rectified px
    float difference = 0;                // D (Eq. 4) in the last round, px; 0 if interpolated
    float leftWidth = 0, rightWidth = 0; // vein width in each view, px (0: not measured)
    // Sine of the angle between the vein and its epipolar line (the smaller of the two views):
    // the disparity of a crossing is uncertain as 1 / tan of that angle.
    float conditioning = 0;
    bool measured = false; // false: disparity interpolated along the branch
    // How far the depth prior (MatchParams::depthPriorConditioning) moved the point along its
    // ray, mm (> 0: deeper than measured). The depth gates judge what was measured.
    float priorShiftMm = 0;
};

// Consecutive matches along one left branch (ordered as the branch's points).
struct MatchRun {
    uint32_t first = 0; // into MatchResult::matches
    uint32_t count = 0;
    int32_t leftBranch = -1;
    int32_t rightBranch = -1; // the right branch of most of its measured matches
};

struct MatchStats {
    int leftPoints = 0;
    int rightPoints = 0;
    int parallelPoints = 0;  // left points along their epipolar line (not matched directly)
    int candidatePoints = 0; // left points with at least one candidate (last round)
    int measured = 0;
    int interpolated = 0;
    int runs = 0;
    int shortRuns = 0;      // dropped as too short
    int conflictRuns = 0;   // dropped for claiming right points of a better run
    int shallowRuns = 0;    // dropped as lying on the skin (with a skin model)
    int faintRuns = 0;      // dropped as faint and along the epipolar lines (unconfirmed)
    int nodeExtensions = 0; // runs continued across a node onto a branch no run reached
    int unmeasuredRuns = 0; // stretches placed at the frame's vein depth (MatchResult::unmeasured)
    int rounds = 0;
    int excludedPoints = 0;     // grazing skin
    int skinPriorPoints = 0;    // with a per-point disparity from the skin
    double residualSigmaPx = 0; // spread of the disparities about the refined transfer
    double maxDifferencePx = 0; // D limit of the last round
    double sweepShiftPx = 0;    // disparity offset the initial sweep chose (no skin prior)
};

// What the matcher expects before it looks (all spans empty or one value per left point).
struct MatchPrior {
    // Where no per-point disparity is given: the transfer (plane-induced or feature homography).
    TransferModel transfer;
    // Expected disparity (rectified px) from the skin scan: the point veinDepthMm below the skin
    // seen along its ray. NaN where the scan does not reach.
    std::span<const float> disparity;
    // Distance from the left camera centre to the skin along each point's ray, mm (NaN: none):
    // the depth gate, and the skin-guided bridging of stretches along epipolar lines.
    std::span<const float> skinRange;
    // |cos| of the angle between that ray and the skin's normal (depth along the normal =
    // depth along the ray x this). Empty: 1.
    std::span<const float> skinFacing;
    // 1 = not a vein point whatever the candidates (its skin is seen at a grazing angle: a
    // silhouette edge, not a vein under the skin).
    std::span<const uint8_t> excluded;
};

struct MatchResult {
    std::vector<PointMatch> matches;
    std::vector<MatchRun> runs;
    // Left stretches no run measures, placed at the frame's vein depth along their rays where
    // the right view supports that (MatchParams::unmeasuredMinPx); unmeasuredRuns index
    // `unmeasured`. Drawn, not measured: they stay out of `matches` and of the 3D veins.
    std::vector<PointMatch> unmeasured;
    std::vector<MatchRun> unmeasuredRuns;
    TransferModel transfer; // the refined transfer of the last round
    MatchStats stats;

    void clear() {
        matches.clear();
        runs.clear();
        unmeasured.clear();
        unmeasuredRuns.clear();
        stats = {};
    }
};

class CenterlineMatcher {
public:
    explicit CenterlineMatcher(const StereoGeometry& geometry, const MatchParams& params = {});

    void setParams(const MatchParams& params) { params_ = params; }
    [[nodiscard]] const MatchParams& params() const { return params_; }

    Status match(const segmentation::CenterlineGraph& left,
                 const segmentation::CenterlineGraph& right, const MatchPrior& prior,
                 MatchResult& out);

    // Rectified positions of the last frame's graph points (for tests and the tracker).
    [[nodiscard]] std::span<const cv::Point2d> leftRectified() const { return left_.rect; }
    [[nodiscard]] std::span<const cv::Point2d> leftNormalized() const { return left_.norm; }

private:
    struct View {
        std::vector<cv::Point2d> rect, norm, tangent;
        std::vector<float> arc; // along the branch from its first point, input px
        std::vector<int32_t> branch;
    };
    struct Candidate {
        int32_t segment = -1; // right point index at the start of the crossed segment
        float s = 0;          // fraction along the segment
        double x = 0;         // rectified x of the crossing
        double difference = 0;
    };

    void rectifyView(const segmentation::CenterlineGraph& g, Side side, View& v);
    void bucketRight(const segmentation::CenterlineGraph& right);
    void findCandidates(const segmentation::CenterlineGraph& left, const MatchPrior& prior);
    // Where the left point is expected in the right view, and its direction there.
    void expected(size_t i, const MatchPrior& prior, cv::Point2d& p, cv::Point2d& v) const;
    void smoothRanges(const segmentation::CenterlineGraph& left, std::span<const float> range);
    bool refine(const MatchPrior& prior);
    void screenBranch(const segmentation::CenterlineGraph& left,
                      const segmentation::CenterlineGraph& right, int branch);
    void resolveConflicts(const segmentation::CenterlineGraph& right);
    // Points of dead runs, and unchosen points, belong to no run.
    void releaseDeadRuns();
    // Drops the runs isUnconfirmedFaint() names (after the rounds), releasing their points.
    void dropUnconfirmedFaintRuns();
    // Moves the chosen crossings' depths towards the frame's vein depth by their conditioning
    // (MatchParams::depthPriorConditioning); shift_ keeps each one's move along its ray.
    void applyDepthPrior();
    // Disparity of the point `depth` mm beyond the skin along left point i's ray (range_[i]
    // from the camera, so range_[i] must be a number).
    [[nodiscard]] double disparityBeyondSkin(size_t i, double depth) const;
    // Where left point q lies between points a and b along the branch, 0..1 (0 when a == b).
    [[nodiscard]] double arcFraction(int32_t q, int32_t a, int32_t b) const;
    // Disparity of left point q bridged between measured points a and b (a == b: extended).
    [[nodiscard]] double bridged(int32_t q, int32_t a, int32_t b) const;
    // Sine of the angle between the vein and its epipolar line at the chosen crossing of left
    // point i (the smaller of the two views).
    [[nodiscard]] double conditioningOf(int32_t i, const Candidate& c) const;
    // Whether run r lies on a faint branch (faintLeft_ / faintRight_) and its crossings'
    // median conditioning is below MatchParams::faintMinConditioning.
    [[nodiscard]] bool isUnconfirmedFaint(int32_t r);
    // Whether a right centreline passes within `tolerance` of a rectified right point.
    [[nodiscard]] bool rightSupports(cv::Point2d rectified, double tolerance) const;
    void buildMatches(const segmentation::CenterlineGraph& left,
                      const segmentation::CenterlineGraph& right, MatchResult& out);
    // After buildMatches: the branches no run reached continue, from the nodes where runs end,
    // over their stretch along the epipolar lines (MatchParams::maxNodeExtendPx).
    void extendAcrossNodes(const segmentation::CenterlineGraph& left, MatchResult& out);
    // Last: the stretches no run measures that the right view supports at the frame's vein
    // depth, into out.unmeasured (MatchParams::unmeasuredMinPx).
    void placeUnmeasured(const segmentation::CenterlineGraph& left, const MatchPrior& prior,
                         MatchResult& out);
    // Whether the right view shows a centreline (within supportPx) where left point i would be
    // at the frame's vein depth beyond its skin (range_[i] must be a number).
    [[nodiscard]] bool supportedAtFrameDepth(size_t i) const;
    // Left point i placed there: a match with no right point measured.
    [[nodiscard]] PointMatch atFrameDepth(const segmentation::CenterlineGraph& left,
                                          size_t i) const;
    [[nodiscard]] double candidateDisparity(int leftPoint, const Candidate& c) const {
        return left_.rect[static_cast<size_t>(leftPoint)].x - c.x;
    }

    const StereoGeometry* geometry_;
    MatchParams params_;
    View left_, right_;
    double maxDifference_ = 0; // D limit of the current round, px
    double residualSigma_ = 0;
    // The frame's vein depth along the rays (applyDepthPrior's d0), mm.
    double frameVeinDepth_ = 0;
    TransferModel transfer_;   // the current full transfer
    TransferModel residual_;   // the current correction of the per-point prior (invalid: none)
    std::vector<float> range_; // skin ranges smoothed along each branch (NaN: none)
    std::span<const float> facing_;
    int shortRuns_ = 0, conflictRuns_ = 0, shallowRuns_ = 0, faintRuns_ = 0;
    std::vector<double> depths_;
    std::vector<double> conditioning_; // one run's crossings, for their median
    // Per branch of each view, set by match(): faint (flag or contrast), for
    // dropUnconfirmedFaintRuns() and extendAcrossNodes().
    std::vector<uint8_t> faintLeft_, faintRight_;

    // Right segments by rectified row.
    static constexpr double kBucketPx = 4.0;
    double bucketY0_ = 0, bucketH_ = kBucketPx;
    std::vector<int32_t> bucketStart_, bucketItems_;

    // Candidates per left point (CSR).
    std::vector<int32_t> candStart_;
    std::vector<Candidate> cands_;
    std::vector<uint8_t> parallelPoint_;

    // Screening: per left point the chosen candidate (-1 none) and its run.
    std::vector<int32_t> choice_, runOf_;
    std::vector<float> shift_; // applyDepthPrior's move per left point, mm
    struct Run {
        int32_t branch = -1;
        int32_t firstPoint = -1, lastPoint = -1; // left graph point indices
        int32_t count = 0;                       // chosen points
        double cost = 0;
        bool alive = true;
    };
    std::vector<Run> runs_;
    std::vector<int32_t> order_;
    // Viterbi scratch.
    std::vector<int32_t> chain_, stateStart_, back_;
    std::vector<double> cost_;
    // Right point -> run claiming it.
    std::vector<int32_t> owner_;
    // Refit scratch.
    std::vector<cv::Point2d> fitPoints_, basePoints_;
    std::vector<double> fitDisparity_, fitWeight_, baseResidual_;
    std::vector<int32_t> votes_;
    // Node extension scratch: per left branch whether a run lies on it, per node whether a
    // run ends there.
    std::vector<uint8_t> branchReached_, nodeReached_;
    std::vector<uint8_t> placeable_;      // placeUnmeasured: per left point
    std::vector<cv::Point2f> matchedByY_; // placeUnmeasured: matched left pixels, by row
};

} // namespace vl::stereo
