// segmentation_metrics.h - the scores the segmentation is judged by: pixel accuracy,
// sensitivity, specificity and ROC AUC inside a field of view (DRIVE's protocol), Dice, and
// the recall of annotated vein lines within a distance (coarse NIR annotations).
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/segmentation/centerline_graph.h"

namespace vl::segmentation::metrics {

struct BinaryScores {
    double accuracy = 0, sensitivity = 0, specificity = 0, dice = 0;
    long tp = 0, fp = 0, tn = 0, fn = 0;
};

// predicted, truth: non-zero = vessel; fov: non-zero = counted (empty = everywhere).
BinaryScores compare(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& fov);

// Area under the ROC curve of `score` (any range) against truth, inside fov (exact, ties
// counted half).
double auc(const cv::Mat1f& score, const cv::Mat& truth, const cv::Mat& fov);

// One-pixel centreline of a (thick, hand-drawn) line mask.
cv::Mat1b centerlineOf(const cv::Mat& lines);

// Share of the pixels of `reference` (non-zero, e.g. a centreline) that have a non-zero pixel
// of `found` within `tolerancePx` (Euclidean), counted inside fov (empty = everywhere).
double recallWithin(const cv::Mat& reference, const cv::Mat& found, double tolerancePx,
                    const cv::Mat& fov = cv::Mat());

// The centreline graph drawn as 1-px polylines into an image of `size` (0/255): what one view
// shows, without the faint branches unless `withFaint` (those only stereo may confirm).
cv::Mat1b drawCenterlines(const CenterlineGraph& graph, cv::Size size, bool withFaint = false);

} // namespace vl::segmentation::metrics
