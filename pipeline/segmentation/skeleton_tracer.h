// skeleton_tracer.h - a one-pixel-wide skeleton as a graph: nodes (vein ends, junctions) and
// branches (the ordered pixel chains between them).
//
// Feature points come from the neighbourhood, as in the IAS paper: a skeleton pixel with one
// neighbour is an end, with three or more a junction; touching junction pixels are one node.
// Branches are traced from every node along the two-neighbour pixels until the next node; a
// closed loop without nodes gets a joint node at one of its pixels.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace vl::segmentation {

struct SkeletonNode {
    cv::Point2f position; // centroid of the node's pixels (working pixels)
    int firstPixel = 0;   // into SkeletonGraph::nodePixels
    int pixels = 0;
    bool end = false; // a single pixel with one neighbour
    int degree = 0;   // branch ends attached
};

struct SkeletonBranch {
    int first = 0; // into SkeletonGraph::pixels
    int count = 0; // chain pixels, excluding the nodes' own pixels
    int startNode = -1;
    int endNode = -1;
};

struct SkeletonGraph {
    std::vector<SkeletonNode> nodes;
    std::vector<SkeletonBranch> branches;
    std::vector<cv::Point> pixels;     // branch chains
    std::vector<cv::Point> nodePixels; // node clusters
    void clear() {
        nodes.clear();
        branches.clear();
        pixels.clear();
        nodePixels.clear();
    }
};

// Label values of SkeletonTracer::trace's label image.
constexpr int kNoLabel = -1;
[[nodiscard]] inline int nodeLabel(int node) {
    return -2 - node;
} // node pixels: <= -2
[[nodiscard]] inline int labelNode(int label) {
    return -2 - label;
}

class SkeletonTracer {
public:
    // Sizes every buffer for frames of this working size, so that later frames of that size
    // allocate nothing whatever their content.
    void reserve(cv::Size workSize);
    // skel: 0/1 with a background frame one pixel wide. label (CV_32S, skel's size) receives
    // the branch index of each chain pixel, nodeLabel(n) for node pixels, kNoLabel elsewhere.
    void trace(const cv::Mat1b& skel, SkeletonGraph& graph, cv::Mat1i& label);

    // Erases from skel the end branches (an end node and a junction) with fewer than minSpur
    // pixels, with their end pixel, and the isolated branches (end to end, or loops) with
    // fewer than minIsolated. Returns true when something was erased (trace again).
    static bool prune(cv::Mat1b& skel, const SkeletonGraph& graph, int minSpur, int minIsolated);

private:
    std::vector<int> fg_, stack_, members_;
    cv::Mat1b count_;
};

} // namespace vl::segmentation
