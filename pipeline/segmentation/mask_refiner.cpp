// mask_refiner.cpp - see mask_refiner.h.
#include "pipeline/segmentation/mask_refiner.h"

#include <algorithm>
#include <cmath>

#include "pipeline/segmentation/image_kernels.h"

namespace vl::segmentation {

namespace {

float median(std::vector<float>& v, float fallback) {
    if (v.empty())
        return fallback;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid > 1e-12f ? *mid : fallback;
}

// Share of the soft map's range given to pixels outside every branch's region.
constexpr float kOutsideWeight = 0.25f;

} // namespace

void MaskRefiner::reserve(cv::Size s) {
    kernels::viewOf(seed_, s);
    kernels::viewOf(dist_, s);
    kernels::viewOf(tmp_, s);
    kernels::viewOf(visited_, s);
    const size_t n = static_cast<size_t>(s.area());
    samples_.reserve(n);
    for (auto* v : {&seedV_, &pointV_, &pointU_})
        v->reserve(n);
    stack_.reserve(n);
    members_.reserve(n);
}

void MaskRefiner::refine(const CenterlineGraph& graph, const cv::Mat1f& similarity,
                         const cv::Mat1f& iuwt, const cv::Mat1b& mask, const RefineSettings& s,
                         cv::Mat1b& refined, cv::Mat1f& soft) {
    const cv::Size size = similarity.size();
    const int w = size.width;
    const int h = size.height;
    cv::Mat1i seed = kernels::viewOf(seed_, size);
    cv::Mat1f dist = kernels::viewOf(dist_, size);
    cv::Mat1b tmp = kernels::viewOf(tmp_, size);
    cv::Mat1b visited = kernels::viewOf(visited_, size);
    kernels::fill(refined, 0);
    kernels::fill(soft, 0.f);
    if (graph.points.empty())
        return;

    // Centreline pixels as seeds, each carrying the index of its nearest branch point, and
    // the features at each point (the best of its 3x3 neighbourhood: the spline may sit a
    // fraction of a pixel off the ridge).
    kernels::fill(seed, -1);
    const size_t np = graph.points.size();
    pointV_.resize(np);
    pointU_.resize(np);
    seedV_.clear();
    for (size_t i = 0; i < np; ++i) {
        const int x = std::clamp(cvRound(graph.points[i].position.x), 1, w - 2);
        const int y = std::clamp(cvRound(graph.points[i].position.y), 1, h - 2);
        float bv = 0.f, bu = 0.f;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                bv = std::max(bv, similarity(y + dy, x + dx));
                bu = std::max(bu, iuwt(y + dy, x + dx));
            }
        pointV_[i] = bv;
        pointU_[i] = bu;
        seedV_.push_back(bv);
    }
    const auto mark = [&](cv::Point2f q, int index) {
        const int x = cvRound(q.x), y = cvRound(q.y);
        if (x < 0 || y < 0 || x >= w || y >= h || seed(y, x) >= 0)
            return;
        seed(y, x) = index;
    };
    for (const CenterlineBranch& b : graph.branches) {
        for (uint32_t i = 0; i < b.pointCount; ++i) {
            const int index = static_cast<int>(b.firstPoint + i);
            const cv::Point2f p = graph.points[static_cast<size_t>(index)].position;
            mark(p, index);
            if (i + 1 == b.pointCount)
                break;
            const cv::Point2f q = graph.points[static_cast<size_t>(index + 1)].position;
            const float len = std::hypot(q.x - p.x, q.y - p.y);
            const int steps = static_cast<int>(std::ceil(len / 0.5f));
            for (int k = 1; k < steps; ++k) {
                const float a = static_cast<float>(k) / static_cast<float>(steps);
                mark(p + a * (q - p), a < 0.5f ? index : index + 1);
            }
        }
    }
    // The typical centreline similarity: the confidence scale of the soft map.
    const float vRef = median(seedV_, 1.f);
    kernels::nearestSeed(seed, dist);

    // The region around the branches, with its features relative to the nearest point's: a
    // pixel like the centre of its vein is (1, 1) whether the vein is faint or dark, thin or
    // wide; the background is near (0, 0).
    samples_.clear();
    for (int y = 0; y < h; ++y) {
        const uint8_t* m = mask.ptr<uint8_t>(y);
        const int* sd = seed.ptr<int>(y);
        const float* d = dist.ptr<float>(y);
        const float* v = similarity.ptr<float>(y);
        const float* u = iuwt.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            if (!m[x] || sd[x] < 0)
                continue;
            const size_t i = static_cast<size_t>(sd[x]);
            const float half = 0.5f * graph.points[i].width;
            if (d[x] > s.regionWidthFactor * half + s.regionMargin)
                continue;
            const float rv = pointV_[i] > 1e-6f ? v[x] / pointV_[i] : 0.f;
            const float ru = pointU_[i] > 1e-6f ? u[x] / pointU_[i] : 0.f;
            samples_.push_back({std::clamp(rv, -1.f, 2.f), std::clamp(ru, -1.f, 2.f), y * w + x,
                                d[x] / std::max(half, 0.5f), 0});
        }
    }

    // k-means, three clusters, warm-started.
    if (!warm_)
        centre_ = {cv::Point2f(0.f, 0.f), cv::Point2f(0.5f, 0.5f), cv::Point2f(1.f, 1.f)};
    for (int it = 0; it < std::max(1, s.iterations); ++it) {
        double sv[3] = {}, su[3] = {};
        int cnt[3] = {};
        bool moved = false;
        for (Sample& p : samples_) {
            int best = 0;
            float bestD = 1e30f;
            for (int k = 0; k < 3; ++k) {
                const float dv = p.v - centre_[static_cast<size_t>(k)].x;
                const float du = p.u - centre_[static_cast<size_t>(k)].y;
                const float dd = dv * dv + du * du;
                if (dd < bestD) {
                    bestD = dd;
                    best = k;
                }
            }
            moved |= p.label != best;
            p.label = static_cast<uint8_t>(best);
            sv[best] += p.v;
            su[best] += p.u;
            ++cnt[best];
        }
        for (int k = 0; k < 3; ++k)
            if (cnt[k] > 0)
                centre_[static_cast<size_t>(k)] = {static_cast<float>(sv[k] / cnt[k]),
                                                   static_cast<float>(su[k] / cnt[k])};
        if (!moved && it > 0)
            break;
    }
    // Order the clusters background < fuzzy < vein.
    int order[3] = {0, 1, 2};
    std::sort(std::begin(order), std::end(order), [&](int a, int b) {
        return centre_[static_cast<size_t>(a)].x + centre_[static_cast<size_t>(a)].y <
               centre_[static_cast<size_t>(b)].x + centre_[static_cast<size_t>(b)].y;
    });
    int rank[3];
    for (int k = 0; k < 3; ++k)
        rank[order[k]] = k;
    const std::array<cv::Point2f, 3> sorted = {centre_[static_cast<size_t>(order[0])],
                                               centre_[static_cast<size_t>(order[1])],
                                               centre_[static_cast<size_t>(order[2])]};
    centre_ = sorted;
    warm_ = true;

    for (const Sample& p : samples_) {
        const int r = rank[p.label];
        if (r == 2 || (r == 1 && p.rel <= s.fuzzyWidthFactor))
            refined(p.index / w, p.index % w) = 1;
    }
    for (int y = 0; y < h; ++y) {
        const float* d = dist.ptr<float>(y);
        uint8_t* o = refined.ptr<uint8_t>(y);
        const uint8_t* m = mask.ptr<uint8_t>(y);
        for (int x = 0; x < w; ++x)
            if (d[x] == 0.f && m[x])
                o[x] = 1;
    }
    if (s.closingRadius > 0) {
        kernels::dilateSquare(refined, s.closingRadius, tmp, refined);
        kernels::erodeSquare(refined, s.closingRadius, tmp, refined);
        for (int y = 0; y < h; ++y) {
            uint8_t* o = refined.ptr<uint8_t>(y);
            const uint8_t* m = mask.ptr<uint8_t>(y);
            for (int x = 0; x < w; ++x)
                o[x] &= m[x];
        }
    }
    kernels::removeSmallComponents(refined, s.minComponentArea, visited, stack_, members_);

    // Soft map. In the region: the position along the background -> vein centroid axis of
    // the relative features, times the confidence of the nearest centreline point (its
    // similarity against the typical one). Outside: the similarity alone, scaled down, as
    // the structure found no branch for those pixels.
    const cv::Point2f c0 = centre_[0];
    cv::Point2f axis = centre_[2] - c0;
    axis /= std::max(1e-6f, axis.dot(axis));
    for (int y = 0; y < h; ++y) {
        const uint8_t* m = mask.ptr<uint8_t>(y);
        const float* v = similarity.ptr<float>(y);
        float* o = soft.ptr<float>(y);
        for (int x = 0; x < w; ++x)
            o[x] = m[x] ? kOutsideWeight * std::clamp(v[x] / vRef, 0.f, 1.f) : 0.f;
    }
    for (const Sample& p : samples_) {
        const size_t i = static_cast<size_t>(seed(p.index / w, p.index % w));
        const float t = std::clamp((p.v - c0.x) * axis.x + (p.u - c0.y) * axis.y, 0.f, 1.f);
        const float conf = std::clamp(pointV_[i] / vRef, 0.f, 1.f);
        soft(p.index / w, p.index % w) = kOutsideWeight + (1.f - kOutsideWeight) * t * conf;
    }
}

} // namespace vl::segmentation
