// centerline_graph.h - the vein centrelines of one image: what the stereo matcher consumes.
//
// A graph of branches (smooth, ordered centreline polylines, one point every
// sampleSpacingPx, each with its tangent and the vein's width there) that meet at nodes
// (vein ends, bifurcations/crossings). All coordinates are in pixels of the input image,
// OpenCV convention: (0,0) is the centre of the top-left pixel.
//
// The storage is flat (all points of all branches in one vector, each branch a range of it),
// so that a Segmenter reuses the same three vectors frame after frame without allocating and
// a consumer walks a branch as a contiguous span.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

namespace vl::segmentation {

enum class NodeKind : uint8_t {
    End,      // a vein ends here (one branch)
    Junction, // three or more branches meet: bifurcation or crossing
    Joint,    // two branches meet, or the seam of a closed loop
};

[[nodiscard]] inline const char* nodeKindName(NodeKind k) {
    switch (k) {
    case NodeKind::End:
        return "end";
    case NodeKind::Junction:
        return "junction";
    case NodeKind::Joint:
        return "joint";
    }
    return "?";
}

struct CenterlinePoint {
    cv::Point2f position; // px
    cv::Point2f tangent;  // unit vector, pointing towards the next point of the branch
    float width = 0.f;    // vein diameter across the tangent, px
    float strength = 0.f; // vesselness here, 0..1 (the soft map); 0 after a run without maps
                          // until Segmenter::renderMaps()
    float contrast = 0.f; // how much darker the vein is than the skin beside it: the IUWT
                          // response at the centre (log-intensity units when log_intensity,
                          // i.e. about the fraction of light lost); deeper veins are fainter
};

struct CenterlineNode {
    cv::Point2f position; // px
    NodeKind kind = NodeKind::End;
    uint16_t degree = 0; // number of branch ends at this node (a loop counts twice)
};

struct CenterlineBranch {
    uint32_t firstPoint = 0; // index of the first point in CenterlineGraph::points
    uint32_t pointCount = 0; // >= 2
    int32_t startNode = -1;  // node at points[firstPoint]
    int32_t endNode = -1;    // node at the last point (== startNode for a closed loop)
    float length = 0.f;      // arc length, px
    float meanWidth = 0.f;   // px
    // Too faint for one view to call it a vein (mean contrast below
    // CenterlineParams::minBranchContrast): left out of the mask and the soft map, kept in
    // the graph for the stereo matcher, whose second view can confirm it.
    bool faint = false;
};

struct CenterlineGraph {
    cv::Size imageSize; // of the input image
    std::vector<CenterlineNode> nodes;
    std::vector<CenterlineBranch> branches;
    std::vector<CenterlinePoint> points;

    [[nodiscard]] std::span<const CenterlinePoint> pointsOf(const CenterlineBranch& b) const {
        return {points.data() + b.firstPoint, b.pointCount};
    }
    // Empties the graph and keeps the capacity (no allocation on the next fill).
    void clear() {
        nodes.clear();
        branches.clear();
        points.clear();
    }
    // The mean of the branch's point contrasts (what CenterlineParams::minBranchContrast tests).
    [[nodiscard]] float meanContrast(const CenterlineBranch& b) const {
        double sum = 0;
        for (const CenterlinePoint& q : pointsOf(b))
            sum += q.contrast;
        return b.pointCount ? static_cast<float>(sum / b.pointCount) : 0.f;
    }
    // Whether branches a and b are one or share a node (false when either is -1).
    [[nodiscard]] bool branchesMeet(int a, int b) const {
        if (a == b)
            return true;
        if (a < 0 || b < 0)
            return false;
        const CenterlineBranch& A = branches[static_cast<size_t>(a)];
        const CenterlineBranch& B = branches[static_cast<size_t>(b)];
        return A.startNode == B.startNode || A.startNode == B.endNode || A.endNode == B.startNode ||
               A.endNode == B.endNode;
    }
    [[nodiscard]] double totalLength() const {
        double l = 0;
        for (const auto& b : branches)
            l += b.length;
        return l;
    }
};

} // namespace vl::segmentation
