// gap_repair.cpp - see gap_repair.h.
#include "pipeline/segmentation/gap_repair.h"

#include <cmath>

namespace vl::segmentation {

namespace {

constexpr float kStep = 0.7f;       // < 1 px per coordinate with the centring below: 8-connected
constexpr float kCentring = 0.25f;  // sideways pull towards the ridge per step, px
constexpr float kInertia = 0.5f;    // weight of the previous direction against the field's
constexpr float kMaxTurnCos = 0.5f; // the field is ignored where it turns by more than 60 deg

} // namespace

void GapRepairer::reserve(cv::Size s) {
    path_.reserve(static_cast<size_t>(s.width + s.height) * 2);
}

int GapRepairer::repair(cv::Mat1b& skel, const SkeletonGraph& graph, const cv::Mat1i& label,
                        const HessianFeatures& f, const cv::Mat1b& mask,
                        const GapRepairSettings& s) {
    const int w = skel.cols;
    const int h = skel.rows;
    int repaired = 0;
    for (size_t bi = 0; bi < graph.branches.size(); ++bi) {
        const SkeletonBranch& b = graph.branches[bi];
        if (b.count < 2)
            continue;
        for (int side = 0; side < 2; ++side) {
            const int node = side == 0 ? b.startNode : b.endNode;
            const SkeletonNode& n = graph.nodes[static_cast<size_t>(node)];
            if (!n.end)
                continue;
            const int k = std::min(s.tangentPixels, b.count - 1);
            const cv::Point inner = graph.pixels[static_cast<size_t>(
                side == 0 ? b.first + k : b.first + b.count - 1 - k)];
            cv::Point2f pos = n.position;
            cv::Point2f d = pos - cv::Point2f(inner);
            float len = std::hypot(d.x, d.y);
            if (len < 1e-3f)
                continue;
            d /= len;
            path_.clear();
            cv::Point last(cvRound(pos.x), cvRound(pos.y));
            int weak = 0;
            int lastStrong = -1;
            bool hit = false;
            const int ownLabel = static_cast<int>(bi);
            const int ownNode = nodeLabel(node);
            const int steps = static_cast<int>(static_cast<float>(s.maxSteps) / kStep);
            for (int step = 0; step < steps; ++step) {
                const int cx = std::clamp(cvRound(pos.x), 0, w - 1);
                const int cy = std::clamp(cvRound(pos.y), 0, h - 1);
                cv::Point2f v(f.dirX(cy, cx), f.dirY(cy, cx));
                float dot = v.x * d.x + v.y * d.y;
                if (dot < 0) {
                    v = -v;
                    dot = -dot;
                }
                if (dot >= kMaxTurnCos) {
                    d = kInertia * d + (1.f - kInertia) * v;
                    len = std::hypot(d.x, d.y);
                    d /= len;
                }
                cv::Point2f next = pos + kStep * d;
                // Pull towards the ridge: compare the response a little to either side.
                const cv::Point2f nrm(-d.y, d.x);
                const auto ratioAt = [&](cv::Point2f q) {
                    const int qx = cvRound(q.x), qy = cvRound(q.y);
                    if (qx < 0 || qy < 0 || qx >= w || qy >= h)
                        return -1e30f;
                    return f.ratio(qy, qx);
                };
                const float r0 = ratioAt(next);
                const float rl = ratioAt(next + nrm);
                const float rr = ratioAt(next - nrm);
                if (rl > r0 && rl >= rr)
                    next += kCentring * nrm;
                else if (rr > r0)
                    next -= kCentring * nrm;
                pos = next;
                const cv::Point q(cvRound(pos.x), cvRound(pos.y));
                if (q.x < 1 || q.y < 1 || q.x >= w - 1 || q.y >= h - 1 || !mask(q.y, q.x))
                    break;
                if (q == last)
                    continue;
                last = q;
                // Reached another part of the skeleton (not this branch or its end)?
                for (int dy = -1; dy <= 1 && !hit; ++dy)
                    for (int dx = -1; dx <= 1 && !hit; ++dx) {
                        const int yy = q.y + dy, xx = q.x + dx;
                        if (!skel(yy, xx))
                            continue;
                        const int l = label(yy, xx);
                        if (l != ownLabel && l != ownNode)
                            hit = true;
                    }
                path_.push_back(q);
                if (hit)
                    break;
                if (f.ratio(q.y, q.x) >= s.lowThreshold) {
                    weak = 0;
                    lastStrong = static_cast<int>(path_.size()) - 1;
                } else if (++weak > s.maxWeakSteps) {
                    break;
                }
            }
            const int keep = hit ? static_cast<int>(path_.size()) : lastStrong + 1;
            if (keep <= 0)
                continue;
            for (int i = 0; i < keep; ++i)
                skel(path_[static_cast<size_t>(i)].y, path_[static_cast<size_t>(i)].x) = 1;
            ++repaired;
        }
    }
    return repaired;
}

} // namespace vl::segmentation
