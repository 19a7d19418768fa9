// segmenter.cpp - see segmenter.h.
#include "pipeline/segmentation/segmenter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "pipeline/segmentation/image_kernels.h"
#include "pipeline/segmentation/line_profile.h"

namespace vl::segmentation {

namespace {

using Clock = std::chrono::steady_clock;

class StageClock {
public:
    explicit StageClock(StageTimes& t)
        : times_(t)
        , start_(Clock::now())
        , last_(start_) {
        times_ = {};
    }
    void lap(Stage s) {
        const auto now = Clock::now();
        times_.ms[static_cast<size_t>(s)] +=
            std::chrono::duration<double, std::milli>(now - last_).count();
        last_ = now;
    }
    void finish() {
        times_.totalMs = std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
    }

private:
    StageTimes& times_;
    Clock::time_point start_, last_;
};

int toWork(double px, int f) {
    return std::max(0, static_cast<int>(std::lround(px / f)));
}

float bilinear(const cv::Mat1f& img, float x, float y) {
    const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, img.cols - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, img.rows - 1);
    const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
    const float fx = std::clamp(x - static_cast<float>(x0), 0.f, 1.f);
    const float fy = std::clamp(y - static_cast<float>(y0), 0.f, 1.f);
    const float a = img(y0, x0) + fx * (img(y0, x1) - img(y0, x0));
    const float b = img(y1, x0) + fx * (img(y1, x1) - img(y1, x0));
    return a + fy * (b - a);
}

// `to` = the branches of `from` that are not faint, with their points (nodes as they are).
void copyConfirmed(const CenterlineGraph& from, CenterlineGraph& to) {
    to.clear();
    to.imageSize = from.imageSize;
    to.nodes.assign(from.nodes.begin(), from.nodes.end());
    for (const CenterlineBranch& b : from.branches) {
        if (b.faint)
            continue;
        CenterlineBranch c = b;
        c.firstPoint = static_cast<uint32_t>(to.points.size());
        const auto pts = from.pointsOf(b);
        to.points.insert(to.points.end(), pts.begin(), pts.end());
        to.branches.push_back(c);
    }
}

} // namespace

const char* stageName(Stage s) {
    switch (s) {
    case Stage::Prepare:
        return "prepare";
    case Stage::Iuwt:
        return "iuwt";
    case Stage::Hessian:
        return "hessian";
    case Stage::Thinning:
        return "thinning";
    case Stage::Graph:
        return "graph";
    case Stage::Spline:
        return "spline";
    case Stage::Refine:
        return "refine";
    case Stage::Output:
        return "output";
    case Stage::kCount:
        break;
    }
    return "?";
}

Segmenter::Segmenter(const SegmentationParams& params)
    : params_(params) {}

void Segmenter::reserve(cv::Size ws, cv::Size inputSize) {
    for (cv::Mat1f* m :
         {&work_, &iuwt_, &soft_, &softFull_, &maskF_, &featureStore_.similarity,
          &featureStore_.dirX, &featureStore_.dirY, &featureStore_.ratio, &featureStore_.fine})
        kernels::viewOf(*m, ws);
    for (cv::Mat1b* m : {&region_, &analysis_, &skel_, &refined_, &visited_, &featureStore_.rough,
                         &featureStore_.scale})
        kernels::viewOf(*m, ws);
    kernels::viewOf(distance_, ws);
    kernels::viewOf(label_, ws);
    wavelet_.reserve(ws);
    hessian_.reserve(ws);
    thinning_.reserve(ws);
    tracer_.reserve(ws);
    gaps_.reserve(ws);
    spline_.reserve(ws);
    refiner_.reserve(ws);
    hand_.reserve(ws);
    // Bounds: a skeleton has at most one pixel per working pixel, a node or a branch at least
    // a few of them; the graph's points are as many as the branches' lengths in samples.
    const size_t n = static_cast<size_t>(ws.area());
    skeleton_.pixels.reserve(n);
    skeleton_.nodePixels.reserve(n);
    skeleton_.nodes.reserve(n / 2);
    skeleton_.branches.reserve(n / 2);
    for (CenterlineGraph* g : {&workGraph_, &confirmedGraph_}) {
        g->nodes.reserve(n / 2);
        g->branches.reserve(n / 2);
        g->points.reserve(4 * n);
    }
    shifts_.reserve(4 * n);
    branchPts_.reserve(n + 2);
    nodeMap_.reserve(n / 2);
    for (auto* v : {&stack_, &members_})
        v->reserve(n);
    fillOrder_.reserve(n + static_cast<size_t>(std::max(ws.width, ws.height)) +
                       2); // the outside fill
    scratch_.reserve(3 * static_cast<size_t>(inputSize.width) + 255 * 64 + 16);
    scaleWidth_.reserve(kMaxScales);
    reservedFor_ = ws;
}

void Segmenter::clearOutputs(const cv::Mat& image, SegmentationResult& out,
                             const SegmentationOutputs& what) {
    out.graph.clear();
    out.graph.imageSize = image.size();
    out.analysedBox = {};
    upsampleMaps(cv::Mat(), what, out); // roi_ is empty: zero maps
}

void Segmenter::eraseBranch(cv::Mat1b& skel, const SkeletonBranch& b) const {
    for (int i = 0; i < b.count; ++i) {
        const cv::Point& q = skeleton_.pixels[static_cast<size_t>(b.first + i)];
        skel(q.y, q.x) = 0;
    }
}

bool Segmenter::dropOneSidedBranches(cv::Mat1b& skel, float sideSigmas) {
    bool changed = false;
    for (const SkeletonBranch& b : skeleton_.branches) {
        int pass = 0;
        for (int i = 0; i < b.count; ++i) {
            const cv::Point& q = skeleton_.pixels[static_cast<size_t>(b.first + i)];
            pass += darkerThanBothSides(features_, q.x, q.y, sideSigmas);
        }
        if (2 * pass >= b.count)
            continue;
        eraseBranch(skel, b);
        changed = true;
    }
    return changed;
}

bool Segmenter::dropSurfaceLines(cv::Mat1b& skel, const cv::Mat& image, int downsample,
                                 float maxHalfWidthPx) {
    LineProfileSettings ls;
    ls.reach = std::clamp(static_cast<int>(std::ceil(3.f * maxHalfWidthPx)), 6, 32);
    ls.centreSlack = downsample; // the skeleton is whole working pixels
    ls.dark = params_.darkVessels;
    const float f = static_cast<float>(downsample);
    const float half = 0.5f * (f - 1.f);
    bool changed = false;
    for (const SkeletonBranch& b : skeleton_.branches) {
        int measured = 0, sharp = 0;
        for (int i = 0; i < b.count; i += 2) {
            const cv::Point& q = skeleton_.pixels[static_cast<size_t>(b.first + i)];
            const cv::Point2f n(-features_.dirY(q.y, q.x), features_.dirX(q.y, q.x));
            if (n.x == 0.f && n.y == 0.f)
                continue;
            const cv::Point2f c(static_cast<float>(q.x + roi_.x) * f + half,
                                static_cast<float>(q.y + roi_.y) * f + half);
            const float hw = lineHalfWidth(image, c, n, ls);
            if (hw < 0.f)
                continue;
            ++measured;
            sharp += hw < maxHalfWidthPx ? 1 : 0;
        }
        if (measured < 3 || 2 * sharp < measured)
            continue;
        eraseBranch(skel, b);
        changed = true;
    }
    return changed;
}

void Segmenter::fitCentres(const cv::Mat& image, SegmentationResult& out) {
    LineCentreSettings cs;
    cs.maxShift = static_cast<float>(params_.centerline.profileFitMaxShiftPx);
    cs.dark = params_.darkVessels;
    cs.alongHalf = params_.centerline.profileFitAlongPx;
    for (const CenterlineBranch& b : out.graph.branches) {
        CenterlinePoint* pts = out.graph.points.data() + b.firstPoint;
        const int n = static_cast<int>(b.pointCount);
        shifts_.assign(static_cast<size_t>(n), std::numeric_limits<float>::quiet_NaN());
        // Every third point (6 px apart at the default spacing): the shift varies slowly
        // along a vein, and the fit is the costly part.
        for (int i = 0; i < n; i += 3) {
            const CenterlinePoint& q = pts[i];
            const cv::Point2f nrm(-q.tangent.y, q.tangent.x);
            const float sigma = std::max(1.5f, q.width / 2.355f);
            cs.reach = std::clamp(static_cast<int>(std::lround(1.5f * q.width)), 8, 32);
            float sh = 0.f;
            if (fitLineCentre(image, q.position, nrm, sigma, cs, sh))
                shifts_[static_cast<size_t>(i)] = sh;
        }
        // The fitted shifts (every third point) are median-filtered over three neighbours (one
        // profile may catch a neighbouring vein) and interpolated linearly in between, so that
        // the centreline stays smooth. The end points stay on their nodes (branches meet there).
        int prevK = -1;
        float prevShift = 0.f;
        const auto filtered = [&](int k) { // median of the fitted shifts at k - 3, k, k + 3
            float w[3] = {0.f, 0.f, 0.f};
            int m = 0;
            for (int j = std::max(0, k - 3); j <= std::min(n - 1, k + 3) && m < 3; j += 3)
                if (shifts_[static_cast<size_t>(j)] == shifts_[static_cast<size_t>(j)])
                    w[m++] = shifts_[static_cast<size_t>(j)];
            if (m == 0)
                return std::numeric_limits<float>::quiet_NaN();
            return m == 1   ? w[0]
                   : m == 2 ? 0.5f * (w[0] + w[1])
                            : std::max(std::min(w[0], w[1]), std::min(std::max(w[0], w[1]), w[2]));
        };
        for (int k = 0; k < n; k += 3) {
            const float sh = filtered(k);
            if (sh != sh)
                continue;
            const int from = prevK < 0 ? 1 : prevK + 1;
            for (int i = from; i <= k && i + 1 < n; ++i) {
                const float v = prevK < 0
                                    ? sh
                                    : prevShift + (sh - prevShift) * static_cast<float>(i - prevK) /
                                                      static_cast<float>(k - prevK);
                pts[i].position += v * cv::Point2f(-pts[i].tangent.y, pts[i].tangent.x);
            }
            prevK = k;
            prevShift = sh;
        }
        for (int i = prevK + 1; prevK >= 0 && i + 1 < n; ++i) // past the last fitted point
            pts[i].position += prevShift * cv::Point2f(-pts[i].tangent.y, pts[i].tangent.x);
    }
}

namespace {
// dst = src / shading, src scaled to 0..1 as the segmenter reads it (8-bit / 255, 16-bit /
// 65535, float as it is).
template <typename T>
void divideShadingAs(const cv::Mat& src, const cv::Mat1f& shading, float scale, cv::Mat1f& dst) {
    for (int y = 0; y < src.rows; ++y) {
        const T* __restrict in = src.ptr<T>(y);
        const float* __restrict s = shading.ptr<float>(y);
        float* __restrict d = dst.ptr<float>(y);
        for (int x = 0; x < src.cols; ++x)
            d[x] = static_cast<float>(in[x]) * scale / s[x];
    }
}

void divideShading(const cv::Mat& src, const cv::Mat1f& shading, cv::Mat1f& dst) {
    dst.create(src.size());
    switch (src.depth()) {
    case CV_8U:
        divideShadingAs<uint8_t>(src, shading, 1.f / 255.f, dst);
        break;
    case CV_16U:
        divideShadingAs<uint16_t>(src, shading, 1.f / 65535.f, dst);
        break;
    default:
        divideShadingAs<float>(src, shading, 1.f, dst);
    }
}
} // namespace

Status Segmenter::run(const cv::Mat& input, const cv::Mat& fov, SegmentationResult& out,
                      const SegmentationOutputs& what) {
    if (Status s = checkInput(input, fov); !s)
        return s;
    if (!shading_.empty()) {
        const auto t0 = Clock::now();
        divideShading(input, shading_, unshaded_);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        Status s = runOn(unshaded_, fov, out, what);
        if (s) { // the division is part of the preparation
            out.timing.ms[static_cast<size_t>(Stage::Prepare)] += ms;
            out.timing.totalMs += ms;
        }
        return s;
    }
    return runOn(input, fov, out, what);
}

Status Segmenter::checkInput(const cv::Mat& image, const cv::Mat& fov) const {
    if (image.empty())
        return Error::badInput("image is empty");
    if (image.channels() != 1)
        return Error::badInput("image has " + std::to_string(image.channels()) +
                               " channels, expected one");
    if (image.depth() != CV_8U && image.depth() != CV_16U && image.depth() != CV_32F)
        return Error::badInput("image: unsupported depth (8-bit, 16-bit or float expected)");
    if (!fov.empty() && fov.size() != image.size())
        return Error::badInput("FOV mask is " + std::to_string(fov.cols) + "x" +
                               std::to_string(fov.rows) + ", the image " +
                               std::to_string(image.cols) + "x" + std::to_string(image.rows));
    if (!fov.empty() && fov.type() != CV_8UC1)
        return Error::badInput("FOV mask: an 8-bit single-channel image expected");
    if (!shading_.empty() && shading_.size() != image.size())
        return Error::badInput("the shading map is " + std::to_string(shading_.cols) + "x" +
                               std::to_string(shading_.rows) + ", the image " +
                               std::to_string(image.cols) + "x" + std::to_string(image.rows));
    return {};
}

Status Segmenter::runOn(const cv::Mat& image, const cv::Mat& fov, SegmentationResult& out,
                        const SegmentationOutputs& what) {
    const SegmentationParams& p = params_;
    const int f = std::clamp(p.downsample, 1, 8);
    if (Status s = kernels::checkImageSize(image.size(), f, 16); !s)
        return s;
    StageClock clock(out.timing);
    lastInputSize_ = image.size(); // what renderMaps() renders for (no error return below)
    lastFactor_ = f;
    const double toW = 1.0 / f;
    const cv::Size ws(image.cols / f, image.rows / f);
    if (ws != reservedFor_)
        reserve(ws, image.size());
    // The caller's result object reaches its capacity on its first frame.
    const size_t bound = static_cast<size_t>(ws.area());
    if (out.graph.points.capacity() < 4 * bound) {
        out.graph.points.reserve(4 * bound);
        out.graph.branches.reserve(bound / 2);
        out.graph.nodes.reserve(bound / 2);
    }

    // --- prepare ---------------------------------------------------------------------------
    kernels::downsampleBox(image, f, p.darkVessels, p.logIntensity, work_, scratch_);
    region_.create(ws);
    analysis_.create(ws);
    bool separateAnalysis = false;
    if (!fov.empty()) {
        kernels::downsampleMask(fov, f, region_);
        if (const int e = toWork(p.fovBorderPx, f); e > 0) {
            cv::Mat1b tmp = kernels::viewOf(visited_, ws);
            kernels::erodeSquare(region_, e, tmp, region_);
        }
    } else if (p.hand.enabled) {
        hand_.compute(work_, p.darkVessels, p.hand, toW, region_, &analysis_);
        separateAnalysis = true;
    } else {
        kernels::fill(region_, 1);
    }
    refinePending_ = false;
    const cv::Rect box = kernels::nonZeroBounds(region_);
    if (box.empty()) {
        roi_ = {};
        zeroWorkingMaps(ws);
        clearOutputs(image, out, what);
        clock.lap(Stage::Prepare);
        clock.finish();
        return {};
    }
    const double sigmaMax = std::max(p.hessian.sigmaMinPx, p.hessian.sigmaMaxPx) * toW;
    const int iuwtReach = 2 << std::clamp(p.iuwt.lastLevel, 1, 8);
    const int margin = static_cast<int>(std::ceil(std::max(3.0 * sigmaMax, double(iuwtReach)))) + 2;
    roi_ =
        cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin) &
        cv::Rect(0, 0, ws.width, ws.height);
    const cv::Size rs = roi_.size();
    cv::Mat1f img = work_(roi_);
    cv::Mat1b region = region_(roi_);
    // Veins are sought in `analysis` (the hand without its fingers); `region` (the whole hand
    // or FOV) serves for the statistics and the continuation outside it.
    cv::Mat1b analysis = separateAnalysis ? analysis_(roi_) : region;
    separateAnalysis_ = separateAnalysis;
    cv::Mat_<uint16_t> distance = kernels::viewOf(distance_, rs);
    kernels::fillOutsideMask(img, region, margin, distance, fillOrder_);
    clock.lap(Stage::Prepare);

    // --- IUWT ------------------------------------------------------------------------------
    cv::Mat1f enhanced = kernels::viewOf(iuwt_, rs);
    wavelet_.compute(img, p.iuwt, enhanced);
    clock.lap(Stage::Iuwt);

    // --- Hessian features ------------------------------------------------------------------
    HessianFeatures& hf = features_;
    hf.rough = kernels::viewOf(featureStore_.rough, rs);
    hf.similarity = kernels::viewOf(featureStore_.similarity, rs);
    hf.scale = kernels::viewOf(featureStore_.scale, rs);
    hf.dirX = kernels::viewOf(featureStore_.dirX, rs);
    hf.dirY = kernels::viewOf(featureStore_.dirY, rs);
    hf.ratio = kernels::viewOf(featureStore_.ratio, rs);
    hf.fine = kernels::viewOf(featureStore_.fine, rs);
    hessian_.analyze(img, region, p.hessian, toW, hf);
    if (separateAnalysis)
        for (int y = 0; y < rs.height; ++y) {
            uint8_t* r = hf.rough.ptr<uint8_t>(y);
            const uint8_t* a = analysis.ptr<uint8_t>(y);
            for (int x = 0; x < rs.width; ++x)
                r[x] &= a[x];
        }
    clock.lap(Stage::Hessian);

    // --- thinning of the cleaned rough segmentation ---------------------------------------
    cv::Mat1b skel = kernels::viewOf(skel_, rs);
    kernels::copy(hf.rough, skel);
    cv::Mat1b visited = kernels::viewOf(visited_, rs);
    const double area = 1.0 / (f * f);
    kernels::removeSmallComponents(skel,
                                   static_cast<int>(std::lround(p.centerline.minAreaPx2 * area)),
                                   visited, stack_, members_);
    kernels::fillHoles(skel, static_cast<int>(std::lround(p.centerline.holeAreaPx2 * area)),
                       visited, stack_, members_);
    thinning_.thin(skel);
    clock.lap(Stage::Thinning);

    // --- graph: trace, prune, repair gaps along the direction image ---------------------
    cv::Mat1i label = kernels::viewOf(label_, rs);
    const int minSpur = toWork(p.centerline.minSpurPx, f);
    const int minBranch = toWork(p.centerline.minBranchPx, f);
    tracer_.trace(skel, skeleton_, label);
    if (SkeletonTracer::prune(skel, skeleton_, minSpur, minBranch))
        tracer_.trace(skel, skeleton_, label);
    GapRepairSettings gs;
    gs.maxSteps = toWork(p.centerline.gapMaxPx, f);
    gs.maxWeakSteps = toWork(p.centerline.gapMaxWeakPx, f);
    gs.lowThreshold = static_cast<float>(p.hessian.lowThreshold);
    if (gs.maxSteps > 0 && gaps_.repair(skel, skeleton_, label, hf, analysis, gs) > 0) {
        thinning_.thin(skel);
        tracer_.trace(skel, skeleton_, label);
        if (SkeletonTracer::prune(skel, skeleton_, minSpur, minBranch))
            tracer_.trace(skel, skeleton_, label);
    }
    if (p.hessian.sideSigmas > 0 &&
        dropOneSidedBranches(skel, static_cast<float>(p.hessian.sideSigmas)))
        tracer_.trace(skel, skeleton_, label);
    if (p.centerline.surfaceLineHalfWidthPx > 0 &&
        dropSurfaceLines(skel, image, f, static_cast<float>(p.centerline.surfaceLineHalfWidthPx)))
        tracer_.trace(skel, skeleton_, label);
    clock.lap(Stage::Graph);

    // --- spline fitting (working, ROI coordinates) -----------------------------------------
    SplineSettings ss;
    ss.knotSpacing = std::max(2.f, static_cast<float>(p.centerline.knotSpacingPx * toW));
    ss.sampleSpacing = std::max(0.25f, static_cast<float>(p.centerline.sampleSpacingPx * toW));
    ss.smoothness = static_cast<float>(p.centerline.smoothness);
    ss.widthEdgeFraction = static_cast<float>(p.centerline.widthEdgeFraction);
    ss.maxWidth = std::max(1.f, static_cast<float>(p.centerline.maxWidthPx * toW));
    scaleWidth_.resize(static_cast<size_t>(hf.scales));
    for (int k = 0; k < hf.scales; ++k) // a bar of width w answers best near sigma = w / 2.5
        scaleWidth_[static_cast<size_t>(k)] = 2.5f * hf.sigma[static_cast<size_t>(k)];
    workGraph_.clear();
    workGraph_.imageSize = rs;
    nodeMap_.assign(skeleton_.nodes.size(), -1);
    const auto mapNode = [&](int n) {
        int& m = nodeMap_[static_cast<size_t>(n)];
        if (m < 0) {
            m = static_cast<int>(workGraph_.nodes.size());
            CenterlineNode node;
            node.position = skeleton_.nodes[static_cast<size_t>(n)].position;
            workGraph_.nodes.push_back(node);
        }
        return m;
    };
    const float minContrast = static_cast<float>(hasShading() ? p.centerline.minBranchContrastShaded
                                                              : p.centerline.minBranchContrast);
    for (const SkeletonBranch& b : skeleton_.branches) {
        if (b.startNode == b.endNode && b.count < 3)
            continue; // a speck of a loop at a junction
        const SkeletonNode& sn = skeleton_.nodes[static_cast<size_t>(b.startNode)];
        const SkeletonNode& en = skeleton_.nodes[static_cast<size_t>(b.endNode)];
        branchPts_.clear();
        branchPts_.push_back(sn.position);
        for (int i = 0; i < b.count; ++i)
            branchPts_.emplace_back(skeleton_.pixels[static_cast<size_t>(b.first + i)]);
        branchPts_.push_back(en.position);
        BranchSpline::refineToRidge(branchPts_, hf.ratio, hf.dirX, hf.dirY);
        CenterlineBranch cb = spline_.fit(branchPts_, !sn.end, !en.end, enhanced, hf.scale,
                                          scaleWidth_, ss, workGraph_);
        if (cb.pointCount < 2)
            continue;
        cb.faint = minContrast > 0.f && workGraph_.meanContrast(cb) < minContrast; // 0: no test
        cb.startNode = mapNode(b.startNode);
        cb.endNode = mapNode(b.endNode);
        ++workGraph_.nodes[static_cast<size_t>(cb.startNode)].degree;
        ++workGraph_.nodes[static_cast<size_t>(cb.endNode)].degree;
        workGraph_.branches.push_back(cb);
    }
    for (CenterlineNode& n : workGraph_.nodes)
        n.kind =
            n.degree == 1 ? NodeKind::End : (n.degree == 2 ? NodeKind::Joint : NodeKind::Junction);
    clock.lap(Stage::Spline);

    // --- refinement ------------------------------------------------------------------------
    // Only the maps need it (the graph is final): a graph-only run - both views of every 3D
    // frame - leaves it to renderMaps(), should a 2D fallback draw that frame's mask after all.
    if (what.mask || what.vesselness)
        refineMaps();
    else
        refinePending_ = true;
    clock.lap(Stage::Refine);

    // --- outputs at the input resolution ---------------------------------------------------
    const float half = 0.5f * static_cast<float>(f - 1);
    const float ff = static_cast<float>(f);
    out.graph.clear();
    out.graph.imageSize = image.size();
    out.analysedBox = cv::Rect(box.x * f, box.y * f, box.width * f, box.height * f) &
                      cv::Rect(0, 0, image.cols, image.rows);
    for (const CenterlineNode& n : workGraph_.nodes) {
        CenterlineNode m = n;
        m.position = {(n.position.x + static_cast<float>(roi_.x)) * ff + half,
                      (n.position.y + static_cast<float>(roi_.y)) * ff + half};
        out.graph.nodes.push_back(m);
    }
    for (const CenterlineBranch& b : workGraph_.branches) {
        CenterlineBranch c = b;
        c.length *= ff;
        c.meanWidth *= ff;
        out.graph.branches.push_back(c);
    }
    for (const CenterlinePoint& q : workGraph_.points) {
        CenterlinePoint c = q;
        c.strength = refinePending_ ? 0.f : strengthAt(q.position);
        c.position = {(q.position.x + static_cast<float>(roi_.x)) * ff + half,
                      (q.position.y + static_cast<float>(roi_.y)) * ff + half};
        c.width *= ff;
        out.graph.points.push_back(c);
    }
    if (p.centerline.profileFitMaxShiftPx > 0)
        fitCentres(image, out);
    upsampleMaps(fov, what, out);
    clock.lap(Stage::Output);
    clock.finish();
    return {};
}

void Segmenter::refineMaps() {
    const SegmentationParams& p = params_;
    const int f = lastFactor_;
    const double toW = 1.0 / f;
    const double area = 1.0 / (f * f);
    const cv::Size rs = roi_.size();
    HessianFeatures& hf = features_;
    const cv::Mat1f enhanced = kernels::viewOf(iuwt_, rs);
    const cv::Mat1b analysis = separateAnalysis_ ? analysis_(roi_) : region_(roi_);
    cv::Mat1b refined = kernels::viewOf(refined_, rs);
    cv::Mat1f soft = kernels::viewOf(soft_, rs);
    if (p.refine.enabled) {
        RefineSettings rset;
        rset.regionWidthFactor = static_cast<float>(p.refine.regionWidthFactor);
        rset.regionMargin = static_cast<float>(p.refine.regionMarginPx * toW);
        rset.iterations = p.refine.kmeansIterations;
        rset.fuzzyWidthFactor = static_cast<float>(p.refine.fuzzyWidthFactor);
        rset.closingRadius = toWork(p.refine.closingRadiusPx, f);
        rset.minComponentArea = static_cast<int>(std::lround(p.refine.minComponentAreaPx2 * area));
        const bool anyFaint = std::any_of(workGraph_.branches.begin(), workGraph_.branches.end(),
                                          [](const CenterlineBranch& b) { return b.faint; });
        if (anyFaint)
            copyConfirmed(workGraph_, confirmedGraph_);
        refiner_.refine(anyFaint ? confirmedGraph_ : workGraph_, hf.similarity, enhanced, analysis,
                        rset, refined, soft);
        if (p.refine.keepRough) // the refinement only adds to the rough segmentation
            for (int y = 0; y < rs.height; ++y) {
                uint8_t* o = refined.ptr<uint8_t>(y);
                const uint8_t* r = hf.rough.ptr<uint8_t>(y);
                for (int x = 0; x < rs.width; ++x)
                    o[x] |= r[x];
            }
    } else {
        kernels::copy(hf.rough, refined);
        const float scale = 1.f / static_cast<float>(2.0 * std::max(1e-3, p.hessian.threshold));
        for (int y = 0; y < rs.height; ++y)
            for (int x = 0; x < rs.width; ++x)
                soft(y, x) = analysis(y, x) ? std::clamp(hf.ratio(y, x) * scale, 0.f, 1.f) : 0.f;
    }
    zeroWorkingMaps({lastInputSize_.width / f, lastInputSize_.height / f}); // run()'s size
    for (int y = 0; y < rs.height; ++y) {
        const uint8_t* r = refined.ptr<uint8_t>(y);
        float* m = maskF_.ptr<float>(roi_.y + y) + roi_.x;
        for (int x = 0; x < rs.width; ++x)
            m[x] = r[x] ? 1.f : 0.f;
    }
    kernels::copy(soft, softFull_(roi_));
    refinePending_ = false;
}

void Segmenter::zeroWorkingMaps(cv::Size ws) {
    for (cv::Mat1f* m : {&maskF_, &softFull_}) {
        m->create(ws); // a no-op unless the input size changed
        kernels::fill(*m, 0.f);
    }
}

float Segmenter::strengthAt(cv::Point2f roiPosition) const {
    return bilinear(soft_(cv::Rect(cv::Point(0, 0), roi_.size())), roiPosition.x, roiPosition.y);
}

void Segmenter::upsampleMaps(const cv::Mat& fov, const SegmentationOutputs& what,
                             SegmentationResult& out) {
    const cv::Size size = lastInputSize_;
    const int f = lastFactor_;
    if (roi_.empty()) { // no hand: nothing found
        if (what.mask) {
            out.mask.create(size);
            kernels::fill(out.mask, 0);
        }
        if (what.vesselness) {
            out.vesselness.create(size);
            kernels::fill(out.vesselness, 0.f);
        }
        return;
    }
    const cv::Rect inRoi =
        cv::Rect(roi_.x * f, roi_.y * f, roi_.width * f + f, roi_.height * f + f) &
        cv::Rect(0, 0, size.width, size.height);
    if (what.mask) {
        out.mask.create(size);
        kernels::upsampleThreshold(maskF_, f, inRoi, 0.5f, 255, out.mask, scratch_);
        if (!fov.empty())
            for (int y = inRoi.y; y < inRoi.y + inRoi.height; ++y) {
                uint8_t* m = out.mask.ptr<uint8_t>(y);
                const uint8_t* v = fov.ptr<uint8_t>(y);
                for (int x = inRoi.x; x < inRoi.x + inRoi.width; ++x)
                    m[x] = v[x] ? m[x] : 0;
            }
    }
    if (what.vesselness) {
        out.vesselness.create(size);
        kernels::upsampleBilinear(softFull_, f, inRoi, out.vesselness, scratch_);
        if (!fov.empty())
            for (int y = inRoi.y; y < inRoi.y + inRoi.height; ++y) {
                float* m = out.vesselness.ptr<float>(y);
                const uint8_t* v = fov.ptr<uint8_t>(y);
                for (int x = inRoi.x; x < inRoi.x + inRoi.width; ++x)
                    m[x] = v[x] ? m[x] : 0.f;
            }
    }
}

Status Segmenter::renderMaps(const cv::Mat& fov, const SegmentationOutputs& what,
                             SegmentationResult& out) {
    if (lastInputSize_.empty())
        return Error::badInput("segmenter: no segmented frame to render maps of");
    if (!fov.empty() && (fov.size() != lastInputSize_ || fov.type() != CV_8UC1))
        return Error::badInput("FOV mask: an 8-bit mask of the segmented frame's size expected");
    if (refinePending_ && (what.mask || what.vesselness)) {
        refineMaps();
        // The points of that run's graph get the strength the run left at 0.
        if (out.graph.points.size() == workGraph_.points.size())
            for (size_t i = 0; i < out.graph.points.size(); ++i)
                out.graph.points[i].strength = strengthAt(workGraph_.points[i].position);
    }
    upsampleMaps(fov, what, out);
    return {};
}

} // namespace vl::segmentation
