// centerline_matcher.cpp - see centerline_matcher.h.
#include "pipeline/stereo/centerline_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vl::stereo {

namespace {

using segmentation::CenterlineGraph;

constexpr double kPi = 3.14159265358979323846;

cv::Point2d unit(cv::Point2d v) {
    const double n = std::hypot(v.x, v.y);
    return n > 1e-12 ? v * (1.0 / n) : cv::Point2d(1, 0);
}

} // namespace

CenterlineMatcher::CenterlineMatcher(const StereoGeometry& geometry, const MatchParams& params)
    : geometry_(&geometry)
    , params_(params) {
    // Room for a busy frame (a few thousand centreline points per view), so that the first
    // frames do not grow the buffers piecemeal.
    constexpr size_t kPoints = 8192;
    for (View* v : {&left_, &right_}) {
        v->rect.reserve(kPoints);
        v->norm.reserve(kPoints);
        v->tangent.reserve(kPoints);
        v->arc.reserve(kPoints);
        v->branch.reserve(kPoints);
    }
    bucketStart_.reserve(4096);
    bucketItems_.reserve(4 * kPoints);
    candStart_.reserve(kPoints + 1);
    cands_.reserve(4 * kPoints);
    parallelPoint_.reserve(kPoints);
    choice_.reserve(kPoints);
    runOf_.reserve(kPoints);
    shift_.reserve(kPoints);
    runs_.reserve(1024);
    order_.reserve(1024);
    chain_.reserve(kPoints);
    stateStart_.reserve(kPoints + 1);
    back_.reserve(8 * kPoints);
    cost_.reserve(8 * kPoints);
    owner_.reserve(kPoints);
    depths_.reserve(kPoints);
    conditioning_.reserve(kPoints);
    fitPoints_.reserve(kPoints);
    fitDisparity_.reserve(kPoints);
    fitWeight_.reserve(kPoints);
    votes_.reserve(1024);
    faintLeft_.reserve(1024);
    faintRight_.reserve(1024);
    matchedByY_.reserve(kPoints);
}

void CenterlineMatcher::rectifyView(const CenterlineGraph& g, Side side, View& v) {
    const size_t n = g.points.size();
    v.rect.resize(n);
    v.norm.resize(n);
    v.tangent.resize(n);
    v.arc.resize(n);
    v.branch.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const cv::Point2f& p = g.points[i].position;
        v.rect[i] = geometry_->rectify(side, {p.x, p.y}, &v.norm[i]);
    }
    for (size_t b = 0; b < g.branches.size(); ++b) {
        const auto& br = g.branches[b];
        const size_t first = br.firstPoint, count = br.pointCount;
        float arc = 0;
        for (size_t k = 0; k < count; ++k) {
            const size_t i = first + k;
            v.branch[i] = static_cast<int32_t>(b);
            if (k > 0) {
                const cv::Point2f d = g.points[i].position - g.points[i - 1].position;
                arc += std::hypot(d.x, d.y);
            }
            v.arc[i] = arc;
            // The direction in rectified pixels, from the neighbours (the graph's tangent is in
            // distorted pixels; rectification turns it a little).
            const size_t a = k > 0 ? i - 1 : i, c = k + 1 < count ? i + 1 : i;
            v.tangent[i] = a == c ? cv::Point2d(1, 0) : unit(v.rect[c] - v.rect[a]);
        }
    }
}

void CenterlineMatcher::bucketRight(const CenterlineGraph& right) {
    double y0 = std::numeric_limits<double>::max(), y1 = std::numeric_limits<double>::lowest();
    for (const cv::Point2d& r : right_.rect) {
        y0 = std::min(y0, r.y);
        y1 = std::max(y1, r.y);
    }
    bucketStart_.clear();
    bucketItems_.clear();
    if (right_.rect.empty())
        return;
    bucketY0_ = y0;
    const int buckets = std::clamp(static_cast<int>((y1 - y0) / kBucketPx) + 1, 1, 1 << 14);
    bucketH_ = std::max(kBucketPx, (y1 - y0) / buckets + 1e-9);
    bucketStart_.assign(static_cast<size_t>(buckets) + 1, 0);
    const auto bucketOf = [&](double y) {
        return std::clamp(static_cast<int>((y - bucketY0_) / bucketH_), 0, buckets - 1);
    };
    // Two passes (count, fill) over the segments of every branch.
    for (int pass = 0; pass < 2; ++pass) {
        if (pass == 1) {
            for (int b = 0; b < buckets; ++b)
                bucketStart_[static_cast<size_t>(b) + 1] += bucketStart_[static_cast<size_t>(b)];
            bucketItems_.resize(static_cast<size_t>(bucketStart_.back()));
        }
        for (const auto& br : right.branches)
            for (uint32_t k = 0; k + 1 < br.pointCount; ++k) {
                const int32_t j = static_cast<int32_t>(br.firstPoint + k);
                const double ya = right_.rect[static_cast<size_t>(j)].y;
                const double yb = right_.rect[static_cast<size_t>(j) + 1].y;
                const int b0 = bucketOf(std::min(ya, yb)), b1 = bucketOf(std::max(ya, yb));
                for (int b = b0; b <= b1; ++b) {
                    if (pass == 0) {
                        ++bucketStart_[static_cast<size_t>(b) + 1];
                    } else {
                        // bucketStart_ is the running insertion point in pass 1; restored below.
                        bucketItems_[static_cast<size_t>(bucketStart_[static_cast<size_t>(b)]++)] =
                            j;
                    }
                }
            }
    }
    // Undo the insertion offsets: each start moved to the next bucket's start.
    for (int b = buckets; b > 0; --b)
        bucketStart_[static_cast<size_t>(b)] = bucketStart_[static_cast<size_t>(b) - 1];
    bucketStart_[0] = 0;
}

void CenterlineMatcher::expected(size_t i, const MatchPrior& prior, cv::Point2d& p,
                                 cv::Point2d& v) const {
    const cv::Point2d pl = left_.rect[i];
    const cv::Point2d tl = left_.tangent[i];
    const float base =
        prior.disparity.empty() ? std::numeric_limits<float>::quiet_NaN() : prior.disparity[i];
    if (base == base) {
        // The skin's own disparity there, corrected by the refit; the direction barely shears
        // under a smooth disparity field.
        const double d = base + (residual_.valid() ? residual_.disparityAt(pl) : 0.0);
        p = {pl.x - d, pl.y};
        v = tl;
        return;
    }
    p = transfer_.map(pl);
    v = transfer_.mapDirection(pl, tl);
}

void CenterlineMatcher::smoothRanges(const CenterlineGraph& left, std::span<const float> range) {
    const size_t n = left.points.size();
    range_.assign(n, std::numeric_limits<float>::quiet_NaN());
    if (range.empty())
        return;
    const double half = std::max(0.0, params_.skinSmoothPx);
    for (const auto& br : left.branches) {
        // Sliding window over the arc length (both ends advance monotonically).
        size_t a = br.firstPoint, b = br.firstPoint;
        const size_t end = br.firstPoint + br.pointCount;
        double sum = 0;
        int count = 0;
        for (size_t i = br.firstPoint; i < end; ++i) {
            while (b < end && left_.arc[b] <= left_.arc[i] + half) {
                if (range[b] == range[b]) {
                    sum += range[b];
                    ++count;
                }
                ++b;
            }
            while (a < b && left_.arc[a] < left_.arc[i] - half) {
                if (range[a] == range[a]) {
                    sum -= range[a];
                    --count;
                }
                ++a;
            }
            if (range[i] == range[i] && count > 0)
                range_[i] = static_cast<float>(sum / count);
        }
    }
}

void CenterlineMatcher::findCandidates(const CenterlineGraph& left, const MatchPrior& prior) {
    const MatchParams& p = params_;
    const double sinMin = std::sin(p.minEpipolarAngleDeg * kPi / 180.0);
    const double cosMin = std::cos(p.maxAngleDeg * kPi / 180.0);
    const double fb = geometry_->focal() * geometry_->baseline();
    const double dMin = fb / 3000.0, dMax = fb / 80.0; // 8 cm .. 3 m in front of the rig
    const size_t n = left.points.size();
    const int maxCand = std::max(1, p.maxCandidates);
    candStart_.resize(n + 1);
    parallelPoint_.assign(n, 0);
    cands_.clear();
    const int buckets = static_cast<int>(bucketStart_.size()) - 1;
    for (size_t i = 0; i < n; ++i) {
        candStart_[i] = static_cast<int32_t>(cands_.size());
        const cv::Point2d pl = left_.rect[i];
        const cv::Point2d tl = left_.tangent[i];
        if (!prior.excluded.empty() && prior.excluded[i])
            continue;
        if (std::abs(tl.y) < sinMin) {
            parallelPoint_[i] = 1;
            continue;
        }
        if (buckets <= 0)
            continue;
        const int b = static_cast<int>(std::floor((pl.y - bucketY0_) / bucketH_));
        if (b < 0 || b >= buckets)
            continue;
        cv::Point2d pH, vH;
        expected(i, prior, pH, vH);
        const float range = range_[i];
        const size_t begin = cands_.size();
        for (int32_t k = bucketStart_[static_cast<size_t>(b)];
             k < bucketStart_[static_cast<size_t>(b) + 1]; ++k) {
            const int32_t j = bucketItems_[static_cast<size_t>(k)];
            const cv::Point2d ra = right_.rect[static_cast<size_t>(j)];
            const cv::Point2d rb = right_.rect[static_cast<size_t>(j) + 1];
            const double dy = rb.y - ra.y;
            // Half-open on the segment so that a crossing at a shared point counts once.
            if (!((ra.y <= pl.y && pl.y < rb.y) || (rb.y <= pl.y && pl.y < ra.y)))
                continue;
            const double s = (pl.y - ra.y) / dy;
            const double x = ra.x + s * (rb.x - ra.x);
            const double d = pl.x - x;
            if (d < dMin || d > dMax)
                continue;
            const cv::Point2d tr = unit(right_.tangent[static_cast<size_t>(j)] * (1 - s) +
                                        right_.tangent[static_cast<size_t>(j) + 1] * s);
            if (std::abs(tr.y) < sinMin)
                continue;
            const double cosine = std::abs(vH.x * tr.x + vH.y * tr.y);
            if (cosine < cosMin)
                continue;
            const double D = std::hypot(pH.x - x, pH.y - pl.y) / cosine;
            if (D > maxDifference_)
                continue;
            if (range == range) { // the depth gate: where along the ray the skin is
                const double depth = cv::norm(geometry_->pointFromDisparity(pl, d)) - range;
                if (depth < p.minDepthMm || depth > p.maxDepthMm)
                    continue;
            }
            Candidate c;
            c.segment = j;
            c.s = static_cast<float>(s);
            c.x = x;
            c.difference = D;
            // Keep the best maxCand by D (insertion into the short sorted tail).
            if (static_cast<int>(cands_.size() - begin) < maxCand) {
                cands_.push_back(c);
            } else if (D < cands_.back().difference) {
                cands_.back() = c;
            } else {
                continue;
            }
            for (size_t q = cands_.size() - 1;
                 q > begin && cands_[q].difference < cands_[q - 1].difference; --q)
                std::swap(cands_[q], cands_[q - 1]);
        }
    }
    candStart_[n] = static_cast<int32_t>(cands_.size());
}

bool CenterlineMatcher::refine(const MatchPrior& prior) {
    // The matched points' disparities: against the skin prior where there is one (its error
    // is a smooth field: the veins' depth and the scan's offset), else the whole transfer.
    fitPoints_.clear();
    fitDisparity_.clear();
    basePoints_.clear();
    baseResidual_.clear();
    const size_t n = choice_.size();
    for (size_t i = 0; i < n; ++i) {
        if (choice_[i] < 0)
            continue;
        const double d =
            candidateDisparity(static_cast<int32_t>(i), cands_[static_cast<size_t>(choice_[i])]);
        fitPoints_.push_back(left_.rect[i]);
        fitDisparity_.push_back(d);
        const float base =
            prior.disparity.empty() ? std::numeric_limits<float>::quiet_NaN() : prior.disparity[i];
        if (base == base) {
            basePoints_.push_back(left_.rect[i]);
            baseResidual_.push_back(d - base);
        }
    }
    const auto fit = [&](std::span<const cv::Point2d> pts, std::span<const double> values,
                         double& sigma) {
        fitWeight_.resize(pts.size());
        TransferModel m;
        if (pts.size() >= 60)
            m = fitDisparitySurface(pts, values, 2, 3, fitWeight_, &sigma);
        if (!m.valid())
            m = fitDisparitySurface(pts, values, 1, 3, fitWeight_, &sigma);
        if (!m.valid())
            m = fitDisparitySurface(pts, values, 0, 3, fitWeight_, &sigma);
        return m;
    };
    double sigmaAll = 0, sigmaBase = 0;
    const TransferModel all = fit(fitPoints_, fitDisparity_, sigmaAll);
    if (all.valid())
        transfer_ = all;
    double sigma = sigmaAll;
    if (!basePoints_.empty()) {
        const TransferModel res = fit(basePoints_, baseResidual_, sigmaBase);
        if (res.valid()) {
            residual_ = res;
            sigma = basePoints_.size() * 2 >= fitPoints_.size() ? sigmaBase : sigmaAll;
        }
    }
    if (!all.valid() && !residual_.valid())
        return false;
    residualSigma_ = sigma;
    maxDifference_ = std::max(params_.minDifferencePx, params_.differenceSigmas * sigma);
    return true;
}

void CenterlineMatcher::screenBranch(const CenterlineGraph& left, const CenterlineGraph& right,
                                     int branch) {
    const MatchParams& p = params_;
    const auto& br = left.branches[static_cast<size_t>(branch)];
    chain_.clear();
    for (uint32_t k = 0; k < br.pointCount; ++k) {
        const int32_t i = static_cast<int32_t>(br.firstPoint + k);
        if (candStart_[static_cast<size_t>(i) + 1] > candStart_[static_cast<size_t>(i)])
            chain_.push_back(i);
    }
    if (chain_.empty())
        return;
    const double maxD = std::max(1e-6, maxDifference_);
    const auto unary = [&](const Candidate& c) {
        return p.unmatchedCost * std::min(1.0, c.difference / maxD);
    };
    const auto rightBranchOf = [&](const Candidate& c) {
        return right_.branch[static_cast<size_t>(c.segment)];
    };
    // Transition cost between candidates at two left points; `broken` says the disparity
    // jumped too far to be one vein.
    const auto link = [&](int32_t ia, const Candidate& a, int32_t ib, const Candidate& b,
                          bool& broken) {
        const double span =
            std::abs(left_.arc[static_cast<size_t>(ib)] - left_.arc[static_cast<size_t>(ia)]);
        const double delta = std::abs(candidateDisparity(ib, b) - candidateDisparity(ia, a));
        const double allowed = p.breakPx + p.maxDisparitySlope * span;
        broken = delta > allowed;
        if (broken)
            return p.runStartCost;
        const double sigma = p.smoothPx * std::max(1.0, span / 2.0);
        double cost = std::min(p.runStartCost, (delta / sigma) * (delta / sigma));
        if (!right.branchesMeet(rightBranchOf(a), rightBranchOf(b)))
            cost += p.branchSwitchCost;
        return cost;
    };

    // Viterbi over the chain: states = the point's candidates, then "no match".
    stateStart_.clear();
    int32_t total = 0;
    for (const int32_t i : chain_) {
        stateStart_.push_back(total);
        total += candStart_[static_cast<size_t>(i) + 1] - candStart_[static_cast<size_t>(i)] + 1;
    }
    stateStart_.push_back(total);
    cost_.assign(static_cast<size_t>(total), 0.0);
    back_.assign(static_cast<size_t>(total), -1);
    for (size_t k = 0; k < chain_.size(); ++k) {
        const int32_t i = chain_[k];
        const int32_t c0 = candStart_[static_cast<size_t>(i)];
        const int32_t m = candStart_[static_cast<size_t>(i) + 1] - c0;
        const int32_t s0 = stateStart_[k];
        if (k == 0) {
            for (int32_t s = 0; s < m; ++s)
                cost_[static_cast<size_t>(s0 + s)] =
                    p.runStartCost + unary(cands_[static_cast<size_t>(c0 + s)]);
            cost_[static_cast<size_t>(s0 + m)] = p.unmatchedCost;
            continue;
        }
        const int32_t ip = chain_[k - 1];
        const int32_t cp = candStart_[static_cast<size_t>(ip)];
        const int32_t mp = candStart_[static_cast<size_t>(ip) + 1] - cp;
        const int32_t sp = stateStart_[k - 1];
        for (int32_t s = 0; s <= m; ++s) {
            double best = std::numeric_limits<double>::max();
            int32_t arg = -1;
            for (int32_t a = 0; a <= mp; ++a) {
                const double prev = cost_[static_cast<size_t>(sp + a)];
                double t = 0;
                if (s < m && a < mp) {
                    bool broken = false;
                    t = link(ip, cands_[static_cast<size_t>(cp + a)], i,
                             cands_[static_cast<size_t>(c0 + s)], broken);
                } else if (s < m) {
                    t = p.runStartCost; // a run starts
                }
                if (prev + t < best) {
                    best = prev + t;
                    arg = a;
                }
            }
            const double u = s < m ? unary(cands_[static_cast<size_t>(c0 + s)]) : p.unmatchedCost;
            cost_[static_cast<size_t>(s0 + s)] = best + u;
            back_[static_cast<size_t>(s0 + s)] = arg;
        }
    }
    // Backtrack into choice_.
    {
        const size_t last = chain_.size() - 1;
        const int32_t m = stateStart_[last + 1] - stateStart_[last];
        int32_t s = 0;
        double best = std::numeric_limits<double>::max();
        for (int32_t q = 0; q < m; ++q)
            if (cost_[static_cast<size_t>(stateStart_[last] + q)] < best) {
                best = cost_[static_cast<size_t>(stateStart_[last] + q)];
                s = q;
            }
        for (size_t k = chain_.size(); k-- > 0;) {
            const int32_t i = chain_[k];
            const int32_t c0 = candStart_[static_cast<size_t>(i)];
            const int32_t mm = candStart_[static_cast<size_t>(i) + 1] - c0;
            choice_[static_cast<size_t>(i)] = s < mm ? c0 + s : -1;
            s = back_[static_cast<size_t>(stateStart_[k] + s)];
            if (s < 0)
                s = 0;
        }
    }
    // Runs: chosen chain points joined by unbroken links.
    int32_t current = -1;
    int32_t prevPoint = -1;
    for (const int32_t i : chain_) {
        const int32_t c = choice_[static_cast<size_t>(i)];
        if (c < 0) {
            current = -1;
            continue;
        }
        bool broken = current < 0;
        if (!broken) {
            const Candidate& a =
                cands_[static_cast<size_t>(choice_[static_cast<size_t>(prevPoint)])];
            link(prevPoint, a, i, cands_[static_cast<size_t>(c)], broken);
        }
        if (broken) {
            Run r;
            r.branch = branch;
            r.firstPoint = i;
            runs_.push_back(r);
            current = static_cast<int32_t>(runs_.size()) - 1;
        }
        Run& r = runs_[static_cast<size_t>(current)];
        r.lastPoint = i;
        ++r.count;
        r.cost += unary(cands_[static_cast<size_t>(c)]);
        runOf_[static_cast<size_t>(i)] = current;
        prevPoint = i;
    }
}

void CenterlineMatcher::resolveConflicts(const CenterlineGraph& right) {
    const MatchParams& p = params_;
    // Too short: a coincidence, not a vein. Too shallow: a mark on the skin (a crease, a
    // tendon's shading) that both views see alike - veins lie under the dermis.
    for (size_t r = 0; r < runs_.size(); ++r) {
        Run& run = runs_[r];
        const double length = left_.arc[static_cast<size_t>(run.lastPoint)] -
                              left_.arc[static_cast<size_t>(run.firstPoint)];
        if (length < p.minRunPx) {
            run.alive = false;
            ++shortRuns_;
            continue;
        }
        depths_.clear();
        for (int32_t i = run.firstPoint; i <= run.lastPoint; ++i) {
            const int32_t c = choice_[static_cast<size_t>(i)];
            const float range = range_[static_cast<size_t>(i)];
            if (runOf_[static_cast<size_t>(i)] != static_cast<int32_t>(r) || c < 0 ||
                !(range == range))
                continue;
            const cv::Vec3d X = geometry_->pointFromDisparity(
                left_.rect[static_cast<size_t>(i)],
                candidateDisparity(i, cands_[static_cast<size_t>(c)]));
            const double facing =
                facing_.empty() ? 1.0 : static_cast<double>(facing_[static_cast<size_t>(i)]);
            depths_.push_back((cv::norm(X) - range) * facing);
        }
        if (depths_.size() * 2 > static_cast<size_t>(run.count)) {
            const auto mid = depths_.begin() + static_cast<long>(depths_.size() / 2);
            std::nth_element(depths_.begin(), mid, depths_.end());
            if (*mid < p.minRunDepthMm) {
                run.alive = false;
                ++shallowRuns_;
            }
        }
    }
    // Best runs claim their right points first: the saving over "unmatched" they bring.
    order_.clear();
    for (size_t r = 0; r < runs_.size(); ++r)
        if (runs_[r].alive)
            order_.push_back(static_cast<int32_t>(r));
    std::sort(order_.begin(), order_.end(), [&](int32_t a, int32_t b) {
        const Run& A = runs_[static_cast<size_t>(a)];
        const Run& B = runs_[static_cast<size_t>(b)];
        return A.count * p.unmatchedCost - A.cost > B.count * p.unmatchedCost - B.cost;
    });
    owner_.assign(right.points.size(), -1);
    for (const int32_t r : order_) {
        Run& run = runs_[static_cast<size_t>(r)];
        int conflicts = 0;
        for (int32_t i = run.firstPoint; i <= run.lastPoint; ++i) {
            if (runOf_[static_cast<size_t>(i)] != r || choice_[static_cast<size_t>(i)] < 0)
                continue;
            const int32_t j = cands_[static_cast<size_t>(choice_[static_cast<size_t>(i)])].segment;
            const int32_t o0 = owner_[static_cast<size_t>(j)];
            const int32_t o1 = owner_[static_cast<size_t>(j) + 1];
            if ((o0 >= 0 && o0 != r) || (o1 >= 0 && o1 != r))
                ++conflicts;
        }
        if (conflicts * 10 > run.count * 3) {
            run.alive = false;
            ++conflictRuns_;
            continue;
        }
        for (int32_t i = run.firstPoint; i <= run.lastPoint; ++i) {
            if (runOf_[static_cast<size_t>(i)] != r || choice_[static_cast<size_t>(i)] < 0)
                continue;
            const int32_t j = cands_[static_cast<size_t>(choice_[static_cast<size_t>(i)])].segment;
            int32_t& o0 = owner_[static_cast<size_t>(j)];
            int32_t& o1 = owner_[static_cast<size_t>(j) + 1];
            if ((o0 >= 0 && o0 != r) || (o1 >= 0 && o1 != r)) {
                choice_[static_cast<size_t>(i)] = -1; // that right stretch is another vein's
                --run.count;
                continue;
            }
            o0 = r;
            o1 = r;
        }
    }
    releaseDeadRuns();
}

void CenterlineMatcher::releaseDeadRuns() {
    for (size_t i = 0; i < choice_.size(); ++i) {
        const int32_t r = runOf_[i];
        if (r >= 0 && !runs_[static_cast<size_t>(r)].alive) {
            choice_[i] = -1;
            runOf_[i] = -1;
        } else if (choice_[i] < 0) {
            runOf_[i] = -1;
        }
    }
}

namespace {

// flags[b] = whether branch b of g is faint: flagged by its segmenter or, when minContrast > 0,
// of a lower mean contrast.
void markFaint(const CenterlineGraph& g, double minContrast, std::vector<uint8_t>& flags) {
    flags.resize(g.branches.size());
    for (size_t b = 0; b < g.branches.size(); ++b) {
        const segmentation::CenterlineBranch& br = g.branches[b];
        flags[b] = br.faint || (minContrast > 0 && g.meanContrast(br) < minContrast) ? 1 : 0;
    }
}

} // namespace

void CenterlineMatcher::dropUnconfirmedFaintRuns() {
    faintRuns_ = 0;
    if (params_.faintMinConditioning <= 0)
        return;
    for (size_t r = 0; r < runs_.size(); ++r) {
        if (!runs_[r].alive || !isUnconfirmedFaint(static_cast<int32_t>(r)))
            continue;
        runs_[r].alive = false;
        ++faintRuns_;
    }
    if (faintRuns_ > 0)
        releaseDeadRuns();
}

bool CenterlineMatcher::isUnconfirmedFaint(int32_t r) {
    const Run& run = runs_[static_cast<size_t>(r)];
    int chosen = 0, onFaintRight = 0;
    conditioning_.clear();
    for (int32_t i = run.firstPoint; i <= run.lastPoint; ++i) {
        const int32_t c = choice_[static_cast<size_t>(i)];
        if (runOf_[static_cast<size_t>(i)] != r || c < 0)
            continue;
        const Candidate& cd = cands_[static_cast<size_t>(c)];
        ++chosen;
        const int32_t rb = right_.branch[static_cast<size_t>(cd.segment)];
        onFaintRight += faintRight_[static_cast<size_t>(rb)];
        conditioning_.push_back(conditioningOf(i, cd));
    }
    const bool faint =
        faintLeft_[static_cast<size_t>(run.branch)] != 0 || onFaintRight * 2 > chosen;
    if (!faint || conditioning_.empty())
        return false;
    const auto mid = conditioning_.begin() + static_cast<long>(conditioning_.size() / 2);
    std::nth_element(conditioning_.begin(), mid, conditioning_.end());
    return *mid < params_.faintMinConditioning;
}

double CenterlineMatcher::conditioningOf(int32_t i, const Candidate& c) const {
    const size_t j = static_cast<size_t>(c.segment);
    const cv::Point2d tr =
        unit(right_.tangent[j] * (1.0 - c.s) + right_.tangent[j + 1] * static_cast<double>(c.s));
    return std::min(std::abs(left_.tangent[static_cast<size_t>(i)].y), std::abs(tr.y));
}

void CenterlineMatcher::applyDepthPrior() {
    const MatchParams& p = params_;
    shift_.assign(choice_.size(), 0.f);
    frameVeinDepth_ = p.depthPriorMm;
    const double c0 = p.depthPriorConditioning;
    if (c0 <= 0)
        return;
    const auto depthAlongRay = [&](size_t i, const Candidate& c) {
        const cv::Vec3d X = geometry_->pointFromDisparity(
            left_.rect[i], candidateDisparity(static_cast<int32_t>(i), c));
        return cv::norm(X) - static_cast<double>(range_[i]);
    };
    // The frame's vein depth: what its well-conditioned crossings measure.
    depths_.clear();
    for (size_t i = 0; i < choice_.size(); ++i) {
        if (choice_[i] < 0 || !(range_[i] == range_[i]))
            continue;
        const Candidate& c = cands_[static_cast<size_t>(choice_[i])];
        if (conditioningOf(static_cast<int32_t>(i), c) >= p.depthPriorMinConditioning)
            depths_.push_back(depthAlongRay(i, c));
    }
    double d0 = p.depthPriorMm;
    if (!depths_.empty() && depths_.size() >= static_cast<size_t>(p.depthPriorMinPoints)) {
        const auto mid = depths_.begin() + static_cast<long>(depths_.size() / 2);
        std::nth_element(depths_.begin(), mid, depths_.end());
        d0 = *mid;
    }
    frameVeinDepth_ = d0;
    // Each crossing's depth moves towards d0 by its variance against the prior's: a lateral
    // error e of the centrelines becomes e / c of disparity, so the weight of the measurement
    // is c^2 / (c^2 + c0^2).
    for (size_t i = 0; i < choice_.size(); ++i) {
        if (choice_[i] < 0 || !(range_[i] == range_[i]))
            continue;
        Candidate& c = cands_[static_cast<size_t>(choice_[i])];
        const double k = conditioningOf(static_cast<int32_t>(i), c);
        const double w = k * k / (k * k + c0 * c0);
        const double measured = depthAlongRay(i, c);
        const double depth = d0 + w * (measured - d0);
        c.x = left_.rect[i].x - disparityBeyondSkin(i, depth);
        shift_[i] = static_cast<float>(depth - measured);
    }
}

double CenterlineMatcher::disparityBeyondSkin(size_t i, double depth) const {
    const cv::Point2d n = left_.norm[i];
    const cv::Vec3d X =
        (static_cast<double>(range_[i]) + depth) * cv::normalize(cv::Vec3d(n.x, n.y, 1.0));
    return geometry_->focal() * geometry_->baseline() / geometry_->rectifiedDepth(X);
}

double CenterlineMatcher::arcFraction(int32_t q, int32_t a, int32_t b) const {
    const double sa = left_.arc[static_cast<size_t>(a)], sb = left_.arc[static_cast<size_t>(b)];
    return sb > sa ? std::clamp((left_.arc[static_cast<size_t>(q)] - sa) / (sb - sa), 0.0, 1.0)
                   : 0.0;
}

double CenterlineMatcher::bridged(int32_t q, int32_t a, int32_t b) const {
    const auto disparityOf = [&](int32_t k) {
        return candidateDisparity(k, cands_[static_cast<size_t>(choice_[static_cast<size_t>(k)])]);
    };
    const double t = arcFraction(q, a, b);
    const float ra = range_[static_cast<size_t>(a)], rb = range_[static_cast<size_t>(b)];
    const float rq = range_[static_cast<size_t>(q)];
    if (ra == ra && rb == rb && rq == rq) {
        // The depth below the skin, linear in arc length: the vein follows the hand's shape.
        const auto depthBelow = [&](int32_t k, float range) {
            const cv::Vec3d X =
                geometry_->pointFromDisparity(left_.rect[static_cast<size_t>(k)], disparityOf(k));
            return cv::norm(X) - range;
        };
        const double da = depthBelow(a, ra);
        return disparityBeyondSkin(static_cast<size_t>(q), da + t * (depthBelow(b, rb) - da));
    }
    return disparityOf(a) + t * (disparityOf(b) - disparityOf(a));
}

bool CenterlineMatcher::rightSupports(cv::Point2d r, double tolerance) const {
    const int buckets = static_cast<int>(bucketStart_.size()) - 1;
    if (buckets <= 0)
        return false;
    const int b0 = static_cast<int>(std::floor((r.y - tolerance - bucketY0_) / bucketH_));
    const int b1 = static_cast<int>(std::floor((r.y + tolerance - bucketY0_) / bucketH_));
    for (int b = std::max(0, b0); b <= std::min(buckets - 1, b1); ++b)
        for (int32_t k = bucketStart_[static_cast<size_t>(b)];
             k < bucketStart_[static_cast<size_t>(b) + 1]; ++k) {
            const size_t j = static_cast<size_t>(bucketItems_[static_cast<size_t>(k)]);
            const cv::Point2d a = right_.rect[j], ab = right_.rect[j + 1] - right_.rect[j];
            const double l2 = ab.dot(ab);
            const double t = l2 > 0 ? std::clamp((r - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
            const cv::Point2d d = r - (a + t * ab);
            if (d.dot(d) <= tolerance * tolerance)
                return true;
        }
    return false;
}

void CenterlineMatcher::buildMatches(const CenterlineGraph& left, const CenterlineGraph& right,
                                     MatchResult& out) {
    const MatchParams& p = params_;
    const auto disparityOf = [&](int32_t i) {
        return candidateDisparity(i, cands_[static_cast<size_t>(choice_[static_cast<size_t>(i)])]);
    };
    for (size_t b = 0; b < left.branches.size(); ++b) {
        const auto& br = left.branches[b];
        const int32_t first = static_cast<int32_t>(br.firstPoint);
        const int32_t end = first + static_cast<int32_t>(br.pointCount);
        // Walk the branch; a group is a stretch of chosen points whose unmatched gaps are short
        // and whose disparities agree across them.
        int32_t i = first;
        int32_t emitted = first; // points before this belong to an earlier group
        while (i < end) {
            while (i < end && choice_[static_cast<size_t>(i)] < 0)
                ++i;
            if (i >= end)
                break;
            const int32_t start = i;
            int32_t last = i;
            int32_t k = i + 1;
            while (k < end) {
                if (choice_[static_cast<size_t>(k)] < 0) {
                    ++k;
                    continue;
                }
                const double gap =
                    left_.arc[static_cast<size_t>(k)] - left_.arc[static_cast<size_t>(last)];
                const double delta = std::abs(disparityOf(k) - disparityOf(last));
                const bool sameRun =
                    runOf_[static_cast<size_t>(k)] == runOf_[static_cast<size_t>(last)];
                // One vein across the gap: its disparity changed no faster than a vein's can,
                // and the gap is short (or the screening already linked the two sides).
                if (delta > p.breakPx + p.maxDisparitySlope * gap || (gap > p.maxGapPx && !sameRun))
                    break;
                last = k;
                ++k;
            }
            // Extend over the stretches along epipolar lines at both ends (nothing to cross
            // there), as long as the right view shows a centreline where the point should be.
            const auto extendable = [&](int32_t q, int32_t anchor) {
                if (!parallelPoint_[static_cast<size_t>(q)] ||
                    std::abs(left_.arc[static_cast<size_t>(q)] -
                             left_.arc[static_cast<size_t>(anchor)]) > p.maxExtendPx)
                    return false;
                const double d = bridged(q, anchor, anchor);
                const cv::Point2d r(left_.rect[static_cast<size_t>(q)].x - d,
                                    left_.rect[static_cast<size_t>(q)].y);
                return rightSupports(r, p.supportPx);
            };
            int32_t from = start, to = last;
            while (from - 1 >= emitted && choice_[static_cast<size_t>(from - 1)] < 0 &&
                   extendable(from - 1, start))
                --from;
            while (to + 1 < end && choice_[static_cast<size_t>(to + 1)] < 0 &&
                   extendable(to + 1, last))
                ++to;
            // Emit every left point from `from` to `to`.
            MatchRun run;
            run.first = static_cast<uint32_t>(out.matches.size());
            run.leftBranch = static_cast<int32_t>(b);
            votes_.clear();
            int32_t prevMeasured = start;
            for (int32_t q = from; q <= to; ++q) {
                PointMatch m;
                m.leftPoint = q;
                const auto& lp = left.points[static_cast<size_t>(q)];
                m.leftPixel = lp.position;
                m.leftWidth = lp.width;
                m.leftRect = left_.rect[static_cast<size_t>(q)];
                m.leftArc = left_.arc[static_cast<size_t>(q)];
                const int32_t c = choice_[static_cast<size_t>(q)];
                if (c >= 0 && q >= start && q <= last) {
                    const Candidate& cd = cands_[static_cast<size_t>(c)];
                    const size_t j = static_cast<size_t>(cd.segment);
                    const auto& ra = right.points[j];
                    const auto& rb = right.points[j + 1];
                    m.measured = true;
                    m.rightBranch = right_.branch[j];
                    m.rightParam = static_cast<float>(j) + cd.s;
                    m.rightRect = {cd.x, m.leftRect.y};
                    m.priorShiftMm = shift_[static_cast<size_t>(q)];
                    // Moved by the depth prior: along the epipolar line, off the centreline.
                    m.rightPixel =
                        m.priorShiftMm != 0.f
                            ? cv::Point2f(geometry_->rectifiedToPixel(Side::Right, m.rightRect))
                            : ra.position + cd.s * (rb.position - ra.position);
                    m.rightWidth = ra.width + cd.s * (rb.width - ra.width);
                    m.disparity = m.leftRect.x - cd.x;
                    m.difference = static_cast<float>(cd.difference);
                    m.conditioning = static_cast<float>(conditioningOf(q, cd));
                    prevMeasured = q;
                    ++out.stats.measured;
                    votes_.push_back(m.rightBranch);
                } else {
                    // Bridged between the measured neighbours, or extended from the end.
                    int32_t a = prevMeasured, z = q;
                    if (q < start) {
                        a = z = start;
                    } else if (q > last) {
                        a = z = last;
                    } else {
                        while (z <= last && choice_[static_cast<size_t>(z)] < 0)
                            ++z;
                    }
                    m.disparity = bridged(q, a, z);
                    // bridged() interpolates the depth below the skin linearly, and so the
                    // prior's move.
                    const double t = arcFraction(q, a, z);
                    m.priorShiftMm = static_cast<float>(
                        shift_[static_cast<size_t>(a)] +
                        t * (shift_[static_cast<size_t>(z)] - shift_[static_cast<size_t>(a)]));
                    m.rightRect = {m.leftRect.x - m.disparity, m.leftRect.y};
                    m.rightPixel =
                        cv::Point2f(geometry_->rectifiedToPixel(Side::Right, m.rightRect));
                    ++out.stats.interpolated;
                }
                out.matches.push_back(m);
            }
            run.count = static_cast<uint32_t>(out.matches.size()) - run.first;
            // The right branch most of it lies on.
            std::sort(votes_.begin(), votes_.end());
            int bestCount = 0;
            for (size_t v = 0; v < votes_.size();) {
                size_t w = v;
                while (w < votes_.size() && votes_[w] == votes_[v])
                    ++w;
                if (static_cast<int>(w - v) > bestCount) {
                    bestCount = static_cast<int>(w - v);
                    run.rightBranch = votes_[v];
                }
                v = w;
            }
            out.runs.push_back(run);
            emitted = to + 1;
            i = to + 1;
        }
    }
    out.stats.runs = static_cast<int>(out.runs.size());
}

void CenterlineMatcher::extendAcrossNodes(const CenterlineGraph& left, MatchResult& out) {
    const MatchParams& p = params_;
    if (p.maxNodeExtendPx <= 0 || range_.empty())
        return;
    // The nodes a run ends at (within nodeReachPx of its branch's end), and the branches
    // some run lies on.
    branchReached_.assign(left.branches.size(), 0);
    nodeReached_.assign(left.nodes.size(), 0);
    const auto reach = [&](int32_t node, float distance) {
        if (node >= 0 && distance <= p.nodeReachPx)
            nodeReached_[static_cast<size_t>(node)] = 1;
    };
    for (const MatchRun& run : out.runs) {
        const auto& br = left.branches[static_cast<size_t>(run.leftBranch)];
        branchReached_[static_cast<size_t>(run.leftBranch)] = 1;
        const float firstArc = left_.arc[br.firstPoint];
        const float lastArc = left_.arc[br.firstPoint + br.pointCount - 1];
        reach(br.startNode, out.matches[run.first].leftArc - firstArc);
        reach(br.endNode, lastArc - out.matches[run.first + run.count - 1].leftArc);
    }
    for (size_t b = 0; b < left.branches.size(); ++b) {
        const auto& br = left.branches[b];
        if (branchReached_[b] || faintLeft_[b] || br.startNode == br.endNode)
            continue;
        const int32_t first = static_cast<int32_t>(br.firstPoint);
        const int32_t last = first + static_cast<int32_t>(br.pointCount) - 1;
        int32_t takenFromStart = first - 1; // the last point the start's extension took
        for (int side = 0; side < 2; ++side) {
            const int32_t node = side == 0 ? br.startNode : br.endNode;
            if (node < 0 || !nodeReached_[static_cast<size_t>(node)])
                continue;
            // Walk in from the node while the branch runs along its epipolar lines (past its
            // first nodeReachPx, where it bends into the junction) and the right view shows a
            // centreline where the point would be at the frame's vein depth.
            const int32_t step = side == 0 ? 1 : -1;
            const int32_t from = side == 0 ? first : last;
            const int32_t stop = side == 0 ? last + 1 : takenFromStart;
            const float arc0 = left_.arc[static_cast<size_t>(from)];
            int32_t q = from;
            for (; q != stop; q += step) {
                const size_t qi = static_cast<size_t>(q);
                const float fromNode = std::abs(left_.arc[qi] - arc0);
                if (!(range_[qi] == range_[qi]) || fromNode > p.maxNodeExtendPx ||
                    (!parallelPoint_[qi] && fromNode > p.nodeReachPx))
                    break;
                if (!supportedAtFrameDepth(qi))
                    break;
            }
            if (q == from)
                continue;
            if (side == 0)
                takenFromStart = q - 1;
            MatchRun run;
            run.first = static_cast<uint32_t>(out.matches.size());
            run.leftBranch = static_cast<int32_t>(b);
            const int32_t lo = side == 0 ? from : q + 1, hi = side == 0 ? q - 1 : from;
            for (int32_t k = lo; k <= hi; ++k)
                out.matches.push_back(atFrameDepth(left, static_cast<size_t>(k)));
            run.count = static_cast<uint32_t>(out.matches.size()) - run.first;
            out.stats.interpolated += static_cast<int>(run.count);
            ++out.stats.nodeExtensions;
            out.runs.push_back(run);
        }
    }
    out.stats.runs = static_cast<int>(out.runs.size());
}

bool CenterlineMatcher::supportedAtFrameDepth(size_t i) const {
    return rightSupports(
        {left_.rect[i].x - disparityBeyondSkin(i, frameVeinDepth_), left_.rect[i].y},
        params_.supportPx);
}

PointMatch CenterlineMatcher::atFrameDepth(const CenterlineGraph& left, size_t i) const {
    const double disparity = disparityBeyondSkin(i, frameVeinDepth_);
    PointMatch m;
    m.leftPoint = static_cast<int32_t>(i);
    m.leftPixel = left.points[i].position;
    m.leftWidth = left.points[i].width;
    m.leftRect = left_.rect[i];
    m.leftArc = left_.arc[i];
    m.disparity = disparity;
    m.rightRect = {m.leftRect.x - m.disparity, m.leftRect.y};
    m.rightPixel = cv::Point2f(geometry_->rectifiedToPixel(Side::Right, m.rightRect));
    return m;
}

void CenterlineMatcher::placeUnmeasured(const CenterlineGraph& left, const MatchPrior& prior,
                                        MatchResult& out) {
    const MatchParams& p = params_;
    if (p.unmeasuredMinPx <= 0 || range_.empty())
        return;
    const size_t n = left.points.size();
    // A point is placeable where no run lies on it or next to it (a parallel duplicate of a
    // measured vein would be drawn twice), its skin is known and not grazing, and the right
    // view shows a centreline where it would be at the frame's vein depth.
    placeable_.assign(n, 1);
    matchedByY_.clear();
    for (const PointMatch& m : out.matches) {
        placeable_[static_cast<size_t>(m.leftPoint)] = 0;
        matchedByY_.push_back(m.leftPixel);
    }
    // The matched left pixels by row: a point's clearance looks at those within
    // unmeasuredClearancePx of its row only (was every match for every point).
    std::sort(matchedByY_.begin(), matchedByY_.end(),
              [](cv::Point2f a, cv::Point2f b) { return a.y < b.y; });
    const auto clearance = static_cast<float>(p.unmeasuredClearancePx);
    const float clearance2 = clearance * clearance;
    for (size_t i = 0; i < n; ++i) {
        if (!placeable_[i])
            continue;
        if (!(range_[i] == range_[i]) || (!prior.excluded.empty() && prior.excluded[i]) ||
            !supportedAtFrameDepth(i)) {
            placeable_[i] = 0;
            continue;
        }
        const cv::Point2f q = left.points[i].position;
        auto it = std::lower_bound(matchedByY_.begin(), matchedByY_.end(), q.y - clearance,
                                   [](cv::Point2f a, float y) { return a.y < y; });
        for (; it != matchedByY_.end() && it->y <= q.y + clearance; ++it) {
            const cv::Point2f d = *it - q;
            if (d.x * d.x + d.y * d.y <= clearance2) {
                placeable_[i] = 0;
                break;
            }
        }
    }
    // Each branch's maximal stretches of placeable points, kept when long enough and of a
    // vein's contrast.
    for (size_t b = 0; b < left.branches.size(); ++b) {
        const auto& br = left.branches[b];
        if (br.faint)
            continue;
        const size_t end = br.firstPoint + br.pointCount;
        for (size_t a = br.firstPoint; a < end;) {
            if (!placeable_[a]) {
                ++a;
                continue;
            }
            size_t z = a;
            double contrast = 0;
            while (z < end && placeable_[z])
                contrast += left.points[z++].contrast;
            const double mean = contrast / static_cast<double>(z - a);
            if (left_.arc[z - 1] - left_.arc[a] >= p.unmeasuredMinPx &&
                mean >= p.unmeasuredMinContrast && mean <= p.unmeasuredMaxContrast) {
                MatchRun run;
                run.first = static_cast<uint32_t>(out.unmeasured.size());
                run.count = static_cast<uint32_t>(z - a);
                run.leftBranch = static_cast<int32_t>(b);
                for (size_t k = a; k < z; ++k)
                    out.unmeasured.push_back(atFrameDepth(left, k));
                out.unmeasuredRuns.push_back(run);
            }
            a = z;
        }
    }
    out.stats.unmeasuredRuns = static_cast<int>(out.unmeasuredRuns.size());
}

Status CenterlineMatcher::match(const CenterlineGraph& left, const CenterlineGraph& right,
                                const MatchPrior& prior, MatchResult& out) {
    out.clear();
    const size_t n = left.points.size();
    const auto wrongSize = [&](size_t size, const char* what) {
        return Error::badInput(std::string("match prior: ") + what + " has " +
                               std::to_string(size) + " values for " + std::to_string(n) +
                               " left centreline points");
    };
    if (!prior.disparity.empty() && prior.disparity.size() != n)
        return wrongSize(prior.disparity.size(), "disparity");
    if (!prior.skinRange.empty() && prior.skinRange.size() != n)
        return wrongSize(prior.skinRange.size(), "skinRange");
    if (!prior.excluded.empty() && prior.excluded.size() != n)
        return wrongSize(prior.excluded.size(), "excluded");
    if (!prior.transfer.valid())
        return Error::badInput("match prior: the transfer is not valid");
    const MatchParams& p = params_;
    out.stats.leftPoints = static_cast<int>(n);
    out.stats.rightPoints = static_cast<int>(right.points.size());
    out.transfer = prior.transfer;
    if (left.points.empty() || right.points.empty())
        return {};
    rectifyView(left, Side::Left, left_);
    rectifyView(right, Side::Right, right_);
    // Every frame, whatever the rules that read them (the faint-run rule, the node extension):
    // marked only while the faint-run rule was on, the extension read an earlier frame's flags.
    markFaint(left, p.faintBranchContrast, faintLeft_);
    markFaint(right, p.faintBranchContrast, faintRight_);
    bucketRight(right);
    smoothRanges(left, prior.skinRange);
    facing_ = prior.skinFacing.size() == n ? prior.skinFacing : std::span<const float>();

    transfer_ = prior.transfer;
    residual_ = {};
    residualSigma_ = 0;
    int withBase = 0;
    for (const float d : prior.disparity)
        withBase += d == d;
    out.stats.skinPriorPoints = withBase;
    maxDifference_ =
        static_cast<size_t>(withBase) * 2 >= n ? p.skinMaxDifferencePx : p.initialMaxDifferencePx;
    const auto screen = [&]() {
        findCandidates(left, prior);
        choice_.assign(n, -1);
        runOf_.assign(n, -1);
        runs_.clear();
        shortRuns_ = 0;
        conflictRuns_ = 0;
        shallowRuns_ = 0;
        for (size_t b = 0; b < left.branches.size(); ++b)
            screenBranch(left, right, static_cast<int>(b));
        resolveConflicts(right);
        // What the surviving runs save over leaving every point unmatched.
        double saving = 0;
        for (const Run& r : runs_)
            if (r.alive)
                saving += r.count * p.unmatchedCost - r.cost - p.runStartCost;
        return saving;
    };
    // Without the skin's per-point prior the transfer may be far off (a hand nearer or further
    // than the rig's convergence point): sweep its disparity over the rig's depth range, in
    // steps the D limit overlaps, and keep the offset whose screening saves the most.
    if (static_cast<size_t>(withBase) * 2 < n && p.sweepStepPx > 0) {
        const TransferModel base = prior.transfer;
        double best = screen(), bestShift = 0;
        for (double shift = -p.sweepRangePx; shift <= p.sweepRangePx; shift += p.sweepStepPx) {
            if (shift == 0)
                continue;
            transfer_ = base.shifted(shift);
            const double saving = screen();
            if (saving > best) {
                best = saving;
                bestShift = shift;
            }
        }
        transfer_ = base.shifted(bestShift);
        out.stats.sweepShiftPx = bestShift;
    }
    const int rounds = 1 + std::max(0, p.refinements);
    for (int round = 0; round < rounds; ++round) {
        screen();
        out.stats.rounds = round + 1;
        if (round + 1 == rounds || !refine(prior))
            break; // the last round, or too few matches to refine: keep what there is
    }
    out.transfer = transfer_;
    out.stats.residualSigmaPx = residualSigma_;
    out.stats.maxDifferencePx = maxDifference_;
    out.stats.shortRuns = shortRuns_;
    out.stats.conflictRuns = conflictRuns_;
    out.stats.shallowRuns = shallowRuns_;
    for (size_t i = 0; i < n; ++i) {
        out.stats.parallelPoints += parallelPoint_[i];
        out.stats.candidatePoints += candStart_[i + 1] > candStart_[i] ? 1 : 0;
        out.stats.excludedPoints += !prior.excluded.empty() && prior.excluded[i];
    }
    // After the rounds: a faint vein along the epipolar lines still steadies the refit of the
    // transfer around it, it only is no vein of its own.
    dropUnconfirmedFaintRuns();
    out.stats.faintRuns = faintRuns_;
    applyDepthPrior();
    buildMatches(left, right, out);
    extendAcrossNodes(left, out);
    placeUnmeasured(left, prior, out);
    return {};
}

} // namespace vl::stereo
