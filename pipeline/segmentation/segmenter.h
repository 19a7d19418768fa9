// segmenter.h - vein segmentation of one NIR frame (IAS paper, section 3.1): the reusable
// per-view object the daemon's worker runs on every frame.
//
// Stages: prepare (box-downsample to the working resolution, invert so veins are bright, mask
// of the hand or the given FOV, smooth continuation outside it) -> IUWT enhancement ->
// multi-scale Hessian features -> thinning of the rough segmentation -> skeleton graph with
// spur pruning and gap repair along the direction image -> spline-fitted branches with widths
// -> refined mask and soft map (k-means) -> outputs at the input resolution.
//
// Real time: all stages run at 1/downsample of the input (the veins of a hand are 15-40 px
// wide at 1280x1024; 1/4 keeps them 4-10 px wide, plenty for the Hessian and the centreline,
// which is sub-pixel after the spline fit), and only inside the bounding box of the hand. All
// buffers are members, sized for the whole working frame (vectors to their bounds) on the
// first frame of a size: later frames of that size allocate nothing, whatever they show
// (tests/segmentation/allocation_test.cpp counts it). The k-means centroids are carried from frame
// to frame. `downsample = 1` is the full-accuracy path (used for retinal images).
//
// Not thread-safe: one Segmenter per camera view.
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/segmentation/branch_spline.h"
#include "pipeline/segmentation/centerline_graph.h"
#include "pipeline/segmentation/gap_repair.h"
#include "pipeline/segmentation/hand_mask.h"
#include "pipeline/segmentation/hessian_features.h"
#include "pipeline/segmentation/iuwt.h"
#include "pipeline/segmentation/mask_refiner.h"
#include "pipeline/segmentation/segmentation_params.h"
#include "pipeline/segmentation/skeleton_tracer.h"
#include "pipeline/segmentation/thinning.h"

namespace vl::segmentation {

enum class Stage : int {
    Prepare,  // downsample, hand mask / FOV, continuation outside it
    Iuwt,     // wavelet enhancement
    Hessian,  // four feature images
    Thinning, // rough segmentation cleaned and thinned
    Graph,    // tracing, pruning, gap repair
    Spline,   // branch fitting and widths
    Refine,   // clustering, closing, small components, soft map
    Output,   // input-resolution mask / soft map, graph in input pixels
    kCount
};
[[nodiscard]] const char* stageName(Stage s);

struct StageTimes {
    std::array<double, static_cast<size_t>(Stage::kCount)> ms{};
    double totalMs = 0;
    [[nodiscard]] double operator[](Stage s) const { return ms[static_cast<size_t>(s)]; }
};

// What run() renders at the input resolution (the graph is always produced).
struct SegmentationOutputs {
    bool mask = true;        // SegmentationResult::mask
    bool vesselness = false; // SegmentationResult::vesselness
};

struct SegmentationResult {
    cv::Mat1b mask;        // 0/255, input size (when requested)
    cv::Mat1f vesselness;  // soft map 0..1, input size (when requested)
    CenterlineGraph graph; // input pixels
    cv::Rect analysedBox;  // input pixels: the bounding box of the hand / FOV; empty = no hand
    StageTimes timing;
};

class Segmenter {
public:
    explicit Segmenter(const SegmentationParams& params = {});

    void setParams(const SegmentationParams& params) { params_ = params; }
    [[nodiscard]] const SegmentationParams& params() const { return params_; }

    // image: CV_8UC1, CV_16UC1 or CV_32FC1 (0..1). fov: empty (then the hand mask, or the
    // whole frame when params.hand.enabled is false) or CV_8UC1 of the image's size, non-zero
    // = analyse. Bad input is reported as ErrorKind::BadInput and leaves `out` untouched.
    Status run(const cv::Mat& image, const cv::Mat& fov, SegmentationResult& out,
               const SegmentationOutputs& what = {});

    // Renders the maps of `what` at the input resolution from the last successful run, for a
    // caller that asked run() for less and needs a map after all (the daemon's 2D fallback
    // draws the mask of a frame it first segmented for the 3D overlay). `fov` as given to that
    // run. BadInput when there was no successful run or `fov` does not fit it.
    // A run that rendered no map skipped the refinement stage (only the maps depend on it) and
    // left the points' strength at 0; this refines then, and fills in the strengths of `out`'s
    // graph when it is that run's. The clustering is then warm-started from the last refined
    // frame (the full run's from the frame before).
    Status renderMaps(const cv::Mat& fov, const SegmentationOutputs& what, SegmentationResult& out);

    // The shading of this view by the skin's relief, from a skin scan
    // (structured_light/skin_shading.h): CV_32FC1 of the input's size, around 1; every run
    // divides its input by it before anything else, until it is cleared with an empty Mat. A
    // run whose input is of another size is bad input. The map is shared, not copied: it must
    // not change while it is set (a scan's map is immutable).
    void setShading(const cv::Mat1f& shading) { shading_ = shading; }
    [[nodiscard]] bool hasShading() const { return !shading_.empty(); }

    // Forgets what is carried between frames (the clustering's centroids).
    void reset() { refiner_.reset(); }

    // Working-resolution images of the last run (full working size, valid until the next
    // run), for inspection and tests.
    [[nodiscard]] const cv::Mat1b& workRegion() const { return region_; }     // hand / FOV, 0/1
    [[nodiscard]] const cv::Mat1b& workAnalysis() const { return analysis_; } // without fingers
    // The refined maps (0/1, and the soft map): of the last run that rendered maps, or of the
    // last renderMaps() after a graph-only run.
    [[nodiscard]] const cv::Mat1f& workMask() const { return maskF_; }
    [[nodiscard]] const cv::Mat1f& workVesselness() const { return softFull_; }
    [[nodiscard]] cv::Rect workRoi() const { return roi_; }
    // The Hessian feature images of the last run, as views of size workRoi().size().
    [[nodiscard]] const HessianFeatures& features() const { return features_; }
    [[nodiscard]] cv::Mat1f iuwtImage() const { return iuwt_(cv::Rect(cv::Point(), roi_.size())); }

private:
    [[nodiscard]] Status checkInput(const cv::Mat& image, const cv::Mat& fov) const;
    // run() after its checks, on the input or the input with the shading divided out.
    Status runOn(const cv::Mat& image, const cv::Mat& fov, SegmentationResult& out,
                 const SegmentationOutputs& what);
    // Sizes every buffer for this working (and input) size: see the class comment.
    void reserve(cv::Size workSize, cv::Size inputSize);
    // Clears a traced branch's pixels from the skeleton.
    void eraseBranch(cv::Mat1b& skel, const SkeletonBranch& b) const;
    // Erases the skeleton branches most of whose pixels fail darkerThanBothSides.
    bool dropOneSidedBranches(cv::Mat1b& skel, float sideSigmas);
    // Erases the skeleton branches most of whose pixels are sharper lines in the input image
    // than a vein can be (line_profile.h).
    bool dropSurfaceLines(cv::Mat1b& skel, const cv::Mat& image, int downsample,
                          float maxHalfWidthPx);
    // Moves the output centreline points to the fitted centres of their profiles.
    void fitCentres(const cv::Mat& image, SegmentationResult& out);
    void clearOutputs(const cv::Mat& image, SegmentationResult& out,
                      const SegmentationOutputs& what);
    // The mask / soft map of the last run at the input resolution (zero without a hand).
    void upsampleMaps(const cv::Mat& fov, const SegmentationOutputs& what, SegmentationResult& out);
    // The refinement stage: the refined mask and the soft map of the last run (maskF_,
    // softFull_) from its graph and feature images.
    void refineMaps();
    // maskF_ and softFull_ at the working size ws, all zero.
    void zeroWorkingMaps(cv::Size ws);
    // The refined soft map at a point of the working graph (ROI coordinates).
    [[nodiscard]] float strengthAt(cv::Point2f roiPosition) const;

    SegmentationParams params_;
    Iuwt wavelet_;
    HessianAnalyzer hessian_;
    Thinning thinning_;
    SkeletonTracer tracer_;
    GapRepairer gaps_;
    BranchSpline spline_;
    MaskRefiner refiner_;
    HandMasker hand_;

    cv::Mat1f work_, iuwt_, contrast_, soft_, softFull_, maskF_;
    cv::Mat1b region_, analysis_, skel_, refined_, visited_;
    cv::Mat_<uint16_t> distance_; // the outside fill's distance map
    cv::Mat1i label_;
    HessianFeatures features_, featureStore_;
    SkeletonGraph skeleton_;
    CenterlineGraph workGraph_;
    CenterlineGraph confirmedGraph_; // workGraph_ without its faint branches (the refinement's)
    std::vector<cv::Point2f> branchPts_;
    std::vector<int> nodeMap_, stack_, members_, fillOrder_;
    std::vector<float> scratch_, scaleWidth_, shifts_;
    cv::Rect roi_;
    cv::Size reservedFor_;
    cv::Size lastInputSize_;        // of the last successful run (empty: none yet)
    cv::Mat1f shading_;             // setShading()'s map, or empty
    cv::Mat1f unshaded_;            // the input divided by shading_ (input size, 0..~3)
    int lastFactor_ = 1;            // its downsampling factor
    bool separateAnalysis_ = false; // its veins were sought in analysis_ (else in region_)
    bool refinePending_ = false;    // its maps are not refined yet (a graph-only run)
};

} // namespace vl::segmentation
