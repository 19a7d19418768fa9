// mask_refiner.h - the refined vein mask and the soft vesselness map, from the fitted branches.
//
// As in the IAS paper: the region around the fitted centrelines (within regionWidthFactor
// half-widths of the nearest branch point, found with a chamfer distance transform that also
// carries that point's width) gets two features per pixel, the vein similarity V and the IUWT
// response, each normalised by its median on the centrelines. They are clustered into three
// classes, vein / fuzzy / background, by k-means (Lloyd), then the mask is the vein class, the
// fuzzy pixels inside the fitted width, and the centrelines; morphological closing fills holes
// in the vessels and components below a minimum area are removed.
//
// Why k-means: the two features are normalised to comparable units, the classes are compact
// blobs in that plane (background near 0, vein near 1), and three clusters map directly to the
// paper's three categories. It is deterministic (initialised on the diagonal, then warm-started
// from the previous frame's centroids, which also makes it converge in one or two iterations
// on video), costs O(pixels x 3) per iteration with no exp/log, and needs no allocation. Fuzzy
// c-means would give soft memberships that we would threshold again; a Gaussian mixture fits
// the heavy-tailed background poorly and needs far more arithmetic. The "fuzzy" class is
// resolved by geometry (inside the branch's measured width), which the clustering alone
// cannot know.
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/segmentation/centerline_graph.h"

namespace vl::segmentation {

struct RefineSettings { // in working pixels
    float regionWidthFactor = 2.f;
    float regionMargin = 1.f;
    int iterations = 8;
    float fuzzyWidthFactor = 1.f;
    int closingRadius = 1;
    int minComponentArea = 25;
};

class MaskRefiner {
public:
    // Sizes every buffer for frames of this working size, so that later frames of that size
    // allocate nothing whatever their content.
    void reserve(cv::Size workSize);
    // graph: the fitted branches in the same (working, ROI) coordinates as the images.
    // mask: where the output may be set. Writes `refined` (0/1) and `soft` (0..1).
    void refine(const CenterlineGraph& graph, const cv::Mat1f& similarity, const cv::Mat1f& iuwt,
                const cv::Mat1b& mask, const RefineSettings& s, cv::Mat1b& refined,
                cv::Mat1f& soft);
    // Forgets the previous frame's cluster centres.
    void reset() { warm_ = false; }
    // Centroids of the last run (background, fuzzy, vein), normalised feature units.
    [[nodiscard]] const std::array<cv::Point2f, 3>& centroids() const { return centre_; }

private:
    struct Sample {
        float v, u; // normalised V and IUWT
        int index;  // y * width + x
        float rel;  // distance / half-width of the nearest branch point
        uint8_t label;
    };
    cv::Mat1i seed_;
    cv::Mat1f dist_;
    cv::Mat1b tmp_, visited_;
    std::vector<Sample> samples_;
    std::vector<float> seedV_, pointV_, pointU_;
    std::vector<int> stack_, members_;
    std::array<cv::Point2f, 3> centre_{};
    bool warm_ = false;
};

} // namespace vl::segmentation
