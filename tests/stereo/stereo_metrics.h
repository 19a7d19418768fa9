// stereo_metrics.h - scores a 3D vein reconstruction against a simulated capture's ground truth
// (hal/sim): the figures of issue 7, shared by the accuracy tests and the stereo_eval tool.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "hal/sim/ground_truth.h"
#include "pipeline/segmentation/centerline_graph.h"
#include "pipeline/stereo/vein_reconstructor.h"
#include "pipeline/stereo/vein_set.h"

namespace vl::stereo_test {

// The true veins of one frame as polylines, for nearest-point queries.
class TruthIndex {
public:
    TruthIndex(std::vector<sim::TrueVein> veins, const sim::ViewCentrelines& left,
               const sim::ViewCentrelines& right);

    struct Nearest {
        double distance = 1e9; // mm
        int vein = -1;
        int index = -1; // segment index..index+1
        double t = 0;   // along it
    };
    [[nodiscard]] Nearest nearest(const cv::Vec3d& p) const;
    [[nodiscard]] cv::Vec3d pointAt(const Nearest& n) const; // the nearest point itself, mm
    [[nodiscard]] double radiusAt(const Nearest& n) const;
    [[nodiscard]] double depthAt(const Nearest& n) const;
    [[nodiscard]] const std::vector<sim::TrueVein>& veins() const { return veins_; }
    // visible[v][k]: point k of vein v is visible in both views.
    [[nodiscard]] bool visibleInBoth(int v, int k) const {
        return both_[static_cast<size_t>(v)][static_cast<size_t>(k)] != 0;
    }
    [[nodiscard]] bool visibleInAny(int v, int k) const {
        return any_[static_cast<size_t>(v)][static_cast<size_t>(k)] != 0;
    }

private:
    std::vector<sim::TrueVein> veins_;
    std::vector<std::vector<uint8_t>> both_, any_;
};

struct AccuracyFigures {
    int samples = 0;
    double medianMm = 0, p95Mm = 0;
    double within1mm = 0;       // share of reconstructed samples within 1 mm of a true vein
    int visibleBoth = 0;        // true centreline points visible in both views
    double completeness = 0;    // share of those within 1 mm of a reconstructed sample
    double completenessAny = 0; // the same over the points visible in at least one view
    double radiusMedianErrMm = 0, radiusBiasMm = 0;
    int depthSamples = 0;
    double depthMedianErrMm = 0, depthBiasMm = 0;
    int reprojected = 0;        // measured inlier matches
    double reprojWithin1px = 0; // share reprojecting within 1 px in both views
    double reprojWithin2px = 0;
    double reprojMedianPx = 0; // the larger of the two views, median
};

// Whether a reconstructed sample lies within `mm` of p (what the completeness counts).
[[nodiscard]] bool coveredBy(const stereo::VeinSet& veins, const cv::Vec3d& p, double mm = 1.0);

// Distance from p to the nearest point of a centreline graph, px.
[[nodiscard]] double nearestPx(cv::Point2d p, const segmentation::CenterlineGraph& g);

// `recon` (optional): the reconstructor that produced `veins` (for the reprojection figures).
AccuracyFigures evaluate(const TruthIndex& truth, const stereo::VeinSet& veins,
                         const stereo::VeinReconstructor* recon = nullptr);

struct ProjectorFigures {
    int drawnPixels = 0;
    double drawnWithin1px = 0; // share of drawn pixels within 1 px of the true footprint
    int centrePixels = 0;      // true projector centreline samples (visible in both views)
    double centreDrawnWithin2px = 0;
};
// Against frame 0's footprint (gt.projectorVeinMask()), or the given one (a sequence's frame,
// with `truth` of that frame).
ProjectorFigures evaluateProjector(const sim::GroundTruth& gt, const TruthIndex& truth,
                                   const cv::Mat& projectorFrame);
ProjectorFigures evaluateProjector(const sim::GroundTruth& gt, const TruthIndex& truth,
                                   const cv::Mat& projectorFrame, const cv::Mat& footprint);
// The projector pixel of true centreline point k of vein v that evaluateProjector counts:
// visible in both views, in front of the projector, inside its frame and on the true footprint
// (lit there); nullopt otherwise.
[[nodiscard]] std::optional<cv::Point>
projectorCentrePixel(const sim::GroundTruth& gt, const TruthIndex& truth, size_t v, size_t k);
[[nodiscard]] std::optional<cv::Point> projectorCentrePixel(const sim::GroundTruth& gt,
                                                            const TruthIndex& truth,
                                                            const cv::Mat& footprint, size_t v,
                                                            size_t k);

// How far the segmentation limits the stereo: of the true centreline visible in both views,
// the share found by the segmented centrelines within `tolPx` in each view and in both, and the
// median distance of the found ones (px).
struct SegmentationFigures {
    double foundLeft = 0, foundRight = 0, foundBoth = 0;
    double medianLeftPx = 0, medianRightPx = 0;
    double precisionLeft = 0, precisionRight = 0; // segmented points within tolPx of a true one
};
SegmentationFigures evaluateSegmentation(const TruthIndex& truth, const sim::ViewCentrelines& left,
                                         const sim::ViewCentrelines& right,
                                         const segmentation::CenterlineGraph& leftGraph,
                                         const segmentation::CenterlineGraph& rightGraph,
                                         double tolPx = 2.0);

double quantile(std::vector<double> v, double q);

} // namespace vl::stereo_test
