// gap_repair.h - repairs the centreline skeleton along the vein direction image: vein ends are
// followed along v1 (the direction of least curvature, Fig. 7(d) of the IAS paper) while the
// Hessian response stays above the low threshold, and a walk that reaches another part of the
// skeleton across at most a short weak stretch becomes a bridge. This closes the breaks the
// rough threshold leaves at bifurcations (the side branch stops short of its parent), at vein
// ends and in weak-contrast stretches.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/segmentation/hessian_features.h"
#include "pipeline/segmentation/skeleton_tracer.h"

namespace vl::segmentation {

struct GapRepairSettings { // in working pixels
    int maxSteps = 12;     // longest walk
    int maxWeakSteps = 4;  // longest stretch below lowThreshold inside a bridge
    float lowThreshold = 1.5f;
    int tangentPixels = 5; // chain pixels used for an end's outward direction
};

class GapRepairer {
public:
    // Sizes every buffer for frames of this working size, so that later frames of that size
    // allocate nothing whatever their content.
    void reserve(cv::Size workSize);
    // Draws the accepted extensions and bridges into `skel` (inside `mask`); returns how many.
    int repair(cv::Mat1b& skel, const SkeletonGraph& graph, const cv::Mat1i& label,
               const HessianFeatures& features, const cv::Mat1b& mask, const GapRepairSettings& s);

private:
    std::vector<cv::Point> path_;
};

} // namespace vl::segmentation
