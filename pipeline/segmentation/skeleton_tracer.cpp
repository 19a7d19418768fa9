// skeleton_tracer.cpp - see skeleton_tracer.h.
#include "pipeline/segmentation/skeleton_tracer.h"

#include "pipeline/segmentation/image_kernels.h"

namespace vl::segmentation {

namespace {

constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

} // namespace

void SkeletonTracer::reserve(cv::Size s) {
    kernels::viewOf(count_, s);
    for (auto* v : {&fg_, &stack_, &members_})
        v->reserve(static_cast<size_t>(s.area()));
}

void SkeletonTracer::trace(const cv::Mat1b& skel, SkeletonGraph& graph, cv::Mat1i& label) {
    graph.clear();
    const int w = skel.cols;
    const int h = skel.rows;
    CV_Assert(label.size() == skel.size());
    cv::Mat1b count = kernels::viewOf(count_, skel.size());
    kernels::fill(label, kNoLabel);
    fg_.clear();
    for (int y = 1; y < h - 1; ++y) {
        const uint8_t* up = skel.ptr<uint8_t>(y - 1);
        const uint8_t* r = skel.ptr<uint8_t>(y);
        const uint8_t* dn = skel.ptr<uint8_t>(y + 1);
        uint8_t* c = count.ptr<uint8_t>(y);
        for (int x = 1; x < w - 1; ++x) {
            if (!r[x])
                continue;
            c[x] = static_cast<uint8_t>(up[x - 1] + up[x] + up[x + 1] + r[x - 1] + r[x + 1] +
                                        dn[x - 1] + dn[x] + dn[x + 1]);
            fg_.push_back(y * w + x);
        }
    }
    // Nodes: 8-connected clusters of pixels whose neighbour count is not 2.
    for (int p : fg_) {
        const int y = p / w, x = p % w;
        const int c = count(y, x);
        if (c == 2 || label(y, x) != kNoLabel || c == 0)
            continue;
        const int id = static_cast<int>(graph.nodes.size());
        members_.clear();
        stack_.clear();
        stack_.push_back(p);
        label(y, x) = nodeLabel(id);
        while (!stack_.empty()) {
            const int q = stack_.back();
            stack_.pop_back();
            members_.push_back(q);
            const int qy = q / w, qx = q % w;
            for (int k = 0; k < 8; ++k) {
                const int yy = qy + kDy[k], xx = qx + kDx[k];
                if (skel(yy, xx) && count(yy, xx) != 2 && label(yy, xx) == kNoLabel) {
                    label(yy, xx) = nodeLabel(id);
                    stack_.push_back(yy * w + xx);
                }
            }
        }
        SkeletonNode node;
        node.firstPixel = static_cast<int>(graph.nodePixels.size());
        double sx = 0, sy = 0;
        for (int q : members_) {
            sx += q % w;
            sy += q / w;
            graph.nodePixels.emplace_back(q % w, q / w);
        }
        node.pixels = static_cast<int>(members_.size());
        node.position = {static_cast<float>(sx / node.pixels),
                         static_cast<float>(sy / node.pixels)};
        node.end = node.pixels == 1 && c == 1;
        graph.nodes.push_back(node);
    }
    // Walks a chain from `start` (a chain pixel next to `from`) to the next node pixel.
    const auto walk = [&](int fromNode, int prevIdx, int start) {
        SkeletonBranch b;
        b.first = static_cast<int>(graph.pixels.size());
        b.startNode = fromNode;
        const int id = static_cast<int>(graph.branches.size());
        int prev = prevIdx, cur = start;
        while (true) {
            const int cy = cur / w, cx = cur % w;
            label(cy, cx) = id;
            graph.pixels.emplace_back(cx, cy);
            int next = -1, nodeHit = -1;
            for (int k = 0; k < 8; ++k) {
                const int yy = cy + kDy[k], xx = cx + kDx[k];
                const int q = yy * w + xx;
                if (!skel(yy, xx) || q == prev)
                    continue;
                const int l = label(yy, xx);
                if (l <= -2) {
                    // Do not step straight back into the start node on the first pixel.
                    if (!(labelNode(l) == fromNode && cur == start))
                        nodeHit = labelNode(l);
                } else if (l == kNoLabel) {
                    next = q;
                }
            }
            if (nodeHit >= 0) {
                b.endNode = nodeHit;
                break;
            }
            if (next < 0) {
                b.endNode = fromNode; // only around a loop's seam: closes on itself
                break;
            }
            prev = cur;
            cur = next;
        }
        b.count = static_cast<int>(graph.pixels.size()) - b.first;
        graph.branches.push_back(b);
        ++graph.nodes[static_cast<size_t>(b.startNode)].degree;
        ++graph.nodes[static_cast<size_t>(b.endNode)].degree;
    };
    for (int p : fg_) {
        const int y = p / w, x = p % w;
        const int l = label(y, x);
        if (l > -2)
            continue;
        for (int k = 0; k < 8; ++k) {
            const int yy = y + kDy[k], xx = x + kDx[k];
            if (skel(yy, xx) && label(yy, xx) == kNoLabel && count(yy, xx) == 2)
                walk(labelNode(l), p, yy * w + xx);
        }
    }
    // Closed loops with no node: a joint node at the first pixel met.
    for (int p : fg_) {
        const int y = p / w, x = p % w;
        if (label(y, x) != kNoLabel)
            continue;
        const int id = static_cast<int>(graph.nodes.size());
        SkeletonNode node;
        node.position = {static_cast<float>(x), static_cast<float>(y)};
        node.firstPixel = static_cast<int>(graph.nodePixels.size());
        node.pixels = 1;
        graph.nodePixels.emplace_back(x, y);
        graph.nodes.push_back(node);
        label(y, x) = nodeLabel(id);
        for (int k = 0; k < 8; ++k) {
            const int yy = y + kDy[k], xx = x + kDx[k];
            if (skel(yy, xx) && label(yy, xx) == kNoLabel) {
                walk(id, p, yy * w + xx);
                break;
            }
        }
    }
}

bool SkeletonTracer::prune(cv::Mat1b& skel, const SkeletonGraph& graph, int minSpur,
                           int minIsolated) {
    bool changed = false;
    const auto erase = [&](const SkeletonBranch& b) {
        for (int i = 0; i < b.count; ++i) {
            const cv::Point& q = graph.pixels[static_cast<size_t>(b.first + i)];
            skel(q.y, q.x) = 0;
        }
        changed = true;
    };
    const auto eraseNode = [&](int n) {
        const SkeletonNode& node = graph.nodes[static_cast<size_t>(n)];
        for (int i = 0; i < node.pixels; ++i) {
            const cv::Point& q = graph.nodePixels[static_cast<size_t>(node.firstPixel + i)];
            skel(q.y, q.x) = 0;
        }
    };
    for (const SkeletonBranch& b : graph.branches) {
        const SkeletonNode& s = graph.nodes[static_cast<size_t>(b.startNode)];
        const SkeletonNode& e = graph.nodes[static_cast<size_t>(b.endNode)];
        const int length = b.count + 1;
        if (s.end && e.end) {
            if (length < minIsolated) {
                erase(b);
                eraseNode(b.startNode);
                eraseNode(b.endNode);
            }
        } else if (b.startNode == b.endNode && s.degree == 2) {
            if (length < minIsolated) {
                erase(b);
                eraseNode(b.startNode);
            }
        } else if (s.end != e.end && length < minSpur) {
            erase(b);
            eraseNode(s.end ? b.startNode : b.endNode);
        }
    }
    // Isolated single pixels and node-only specks (no branch) are dropped as well.
    for (size_t n = 0; n < graph.nodes.size(); ++n)
        if (graph.nodes[n].degree == 0 && graph.nodes[n].pixels < minIsolated) {
            eraseNode(static_cast<int>(n));
            changed = true;
        }
    return changed;
}

} // namespace vl::segmentation
