// vein_reconstructor.cpp - see vein_reconstructor.h.
#include "pipeline/stereo/vein_reconstructor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "pipeline/stereo/transfer_prior.h"

namespace vl::stereo {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string sizeText(cv::Size s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// Exponential running mean; the first value starts it.
void update(double& mean, double value) {
    mean = mean > 0 ? 0.8 * mean + 0.2 * value : value;
}

} // namespace

const char* frameModeName(FrameMode mode) {
    return mode == FrameMode::Full ? "full" : "tracked";
}

VeinReconstructor::VeinReconstructor(const geometry::Rig& rig, const StereoParams& params)
    : params_(params)
    , geometry_(std::make_unique<StereoGeometry>(rig))
    , matcher_(*geometry_, params.match)
    , triangulator_(*geometry_)
    , fitter_(*geometry_, params.fit)
    , tracker_(*geometry_, params.track)
    , prior_(buildPrior(*geometry_, params.prior, nullptr)) {
    constexpr size_t kMatches = 8192;
    skinRange_.reserve(kMatches);
    skinDisparity_.reserve(kMatches);
    skinFacing_.reserve(kMatches);
    excluded_.reserve(kMatches);
    points_.reserve(kMatches);
    fitted_.reserve(kMatches);
    valid_.reserve(kMatches);
    inlier_.reserve(kMatches);
    veinOf_.reserve(kMatches);
    keptIndex_.reserve(1024);
    veinDepths_.reserve(kMatches);
    veinShifts_.reserve(kMatches);
    seeds_.reserve(kMatches);
    match_.matches.reserve(kMatches);
    match_.runs.reserve(1024);
    last_.samples.reserve(kMatches);
    last_.veins.reserve(1024);
}

void VeinReconstructor::setParams(const StereoParams& params) {
    params_ = params;
    matcher_.setParams(params.match);
    fitter_.setParams(params.fit);
    tracker_.setParams(params.track);
    prior_ = buildPrior(*geometry_, params.prior, skin_.get());
}

void VeinReconstructor::setSkin(std::shared_ptr<const structured_light::SkinModel> skin) {
    skin_ = skin && !skin->empty() ? std::move(skin) : nullptr;
    prior_ = buildPrior(*geometry_, params_.prior, skin_.get());
}

FrameMode VeinReconstructor::plan(double budgetMs) const {
    if (!haveLast_ || !tracker_.active())
        return FrameMode::Full;
    if (tracker_.framesSinceStart() >= params_.track.maxTrackedFrames)
        return FrameMode::Full;
    return fullMs_ <= budgetMs ? FrameMode::Full : FrameMode::Tracked;
}

bool VeinReconstructor::canFollowOffScan() const {
    return haveLast_ && tracker_.active() &&
           tracker_.framesSinceStart() < params_.track.maxFramesOffScan;
}

void VeinReconstructor::computeDepths(VeinSet& veins, bool useSkin) const {
    veins.hasDepth = useSkin;
    if (!useSkin)
        return;
    for (VeinSample& s : veins.samples) {
        const auto above = skin_->skinAbove(cv::Vec3d(s.position));
        s.depthMm =
            above ? static_cast<float>(above->distance) : std::numeric_limits<float>::quiet_NaN();
    }
}

double VeinReconstructor::priorShiftOf(size_t vein) {
    veinShifts_.clear();
    for (size_t i = 0; i < veinOf_.size(); ++i) {
        if (veinOf_[i] != static_cast<int32_t>(vein) || !inlier_[i])
            continue;
        const PointMatch& m = match_.matches[i];
        const size_t lp = static_cast<size_t>(m.leftPoint);
        const float facing = lp < skinFacing_.size() ? skinFacing_[lp] : 1.f;
        veinShifts_.push_back(m.priorShiftMm * facing); // along the normal, as depthMm
    }
    if (veinShifts_.empty())
        return 0;
    const auto mid = veinShifts_.begin() + static_cast<long>(veinShifts_.size() / 2);
    std::nth_element(veinShifts_.begin(), mid, veinShifts_.end());
    return *mid;
}

int VeinReconstructor::dropShallowVeins(VeinSet& veins) {
    if (!veins.hasDepth)
        return 0;
    keptIndex_.assign(veins.veins.size(), -1);
    size_t keptVeins = 0, keptSamples = 0;
    for (size_t v = 0; v < veins.veins.size(); ++v) {
        const VeinCurve curve = veins.veins[v];
        veinDepths_.clear();
        for (const VeinSample& s : veins.samplesOf(curve))
            if (s.depthMm == s.depthMm)
                veinDepths_.push_back(s.depthMm);
        // Where the skin model does not reach most of the vein, there is nothing to judge by.
        if (veinDepths_.size() * 2 > curve.count) {
            const auto mid = veinDepths_.begin() + static_cast<long>(veinDepths_.size() / 2);
            std::nth_element(veinDepths_.begin(), mid, veinDepths_.end());
            // Judged on the depth the cameras measured: the matcher's depth prior moves poorly
            // conditioned stretches towards the frame's vein depth, and would carry a mark on
            // the skin below the gate with them.
            if (*mid - priorShiftOf(v) < params_.fit.minVeinDepthMm)
                continue;
        }
        keptIndex_[v] = static_cast<int32_t>(keptVeins);
        // Compact in place: the kept samples move down over the dropped ones (std::copy
        // wants its destination outside the source range, so not onto themselves).
        if (keptSamples != curve.first)
            std::copy(veins.samples.begin() + curve.first,
                      veins.samples.begin() + curve.first + curve.count,
                      veins.samples.begin() + static_cast<long>(keptSamples));
        VeinCurve& kept = veins.veins[keptVeins++];
        kept = curve;
        kept.first = static_cast<uint32_t>(keptSamples);
        keptSamples += curve.count;
    }
    const int dropped = static_cast<int>(veins.veins.size() - keptVeins);
    if (dropped == 0)
        return 0;
    veins.veins.resize(keptVeins);
    veins.samples.resize(keptSamples);
    for (size_t i = 0; i < veinOf_.size(); ++i) {
        if (veinOf_[i] < 0)
            continue;
        veinOf_[i] = keptIndex_[static_cast<size_t>(veinOf_[i])];
        if (veinOf_[i] < 0)
            inlier_[i] = 0;
    }
    return dropped;
}

Status VeinReconstructor::reconstruct(const StereoFrame& frame, VeinFrame& out) {
    out.veins.clear();
    out.unmeasured.clear();
    out.report = {};
    out.report.mode = FrameMode::Full;
    out.report.timing.segmentationMs = frame.segmentationMs;
    if (!frame.left || !frame.right)
        return Error::badInput("stereo frame: both centreline graphs are needed");
    const geometry::Rig& rig = geometry_->rig();
    if (frame.left->imageSize != rig.left.size)
        return Error::badInput("left centreline graph is for " + sizeText(frame.left->imageSize) +
                               " images, the left camera is " + sizeText(rig.left.size));
    if (frame.right->imageSize != rig.right.size)
        return Error::badInput("right centreline graph is for " + sizeText(frame.right->imageSize) +
                               " images, the right camera is " + sizeText(rig.right.size));
    const auto t0 = Clock::now();

    // --- matching -------------------------------------------------------------------------
    auto t = Clock::now();
    const auto& lp = frame.left->points;
    skinRange_.clear();
    skinDisparity_.clear();
    skinFacing_.clear();
    excluded_.clear();
    const bool useSkin = skin_ != nullptr && frame.skinMatchesHand;
    if (useSkin) {
        // Per left point: the skin along its ray (depth gate, bridging), the disparity of a
        // vein veinDepthMm below it (the prior), and whether the skin is seen edge-on there.
        const double cosGrazing = std::cos(params_.prior.maxGrazingDeg * 3.14159265358979 / 180);
        const double fb = geometry_->focal() * geometry_->baseline();
        constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
        for (const auto& p : lp) {
            const auto s = skin_->atPixel({p.position.x, p.position.y});
            if (!s) {
                skinRange_.push_back(kNaN);
                skinDisparity_.push_back(kNaN);
                skinFacing_.push_back(1.f);
                excluded_.push_back(0);
                continue;
            }
            const double range = cv::norm(s->point);
            const double facing = std::abs(s->point.dot(s->normal)) / std::max(1e-9, range);
            const cv::Vec3d vein = s->point - params_.prior.veinDepthMm * s->normal;
            skinRange_.push_back(static_cast<float>(range));
            skinDisparity_.push_back(static_cast<float>(fb / geometry_->rectifiedDepth(vein)));
            skinFacing_.push_back(static_cast<float>(facing));
            excluded_.push_back(facing < cosGrazing ? 1 : 0);
        }
    }
    MatchPrior prior;
    prior.transfer = prior_;
    prior.disparity = skinDisparity_;
    prior.skinRange = skinRange_;
    prior.skinFacing = skinFacing_;
    prior.excluded = excluded_;
    if (auto s = matcher_.match(*frame.left, *frame.right, prior, match_); !s)
        return s;
    out.report.match = match_.stats;
    out.report.timing.matchingMs = msSince(t);

    // --- triangulation --------------------------------------------------------------------
    t = Clock::now();
    const size_t n = match_.matches.size();
    points_.resize(n);
    fitted_.resize(n);
    valid_.resize(n);
    inlier_.resize(n);
    veinOf_.assign(n, -1);
    const auto& lnorm = matcher_.leftNormalized();
    for (size_t i = 0; i < n; ++i) {
        const PointMatch& m = match_.matches[i];
        const cv::Point2d rn = geometry_->unrectify(Side::Right, m.rightRect);
        const Triangulation tr = triangulator_.triangulate(lnorm[static_cast<size_t>(m.leftPoint)],
                                                           rn, m.leftPixel, m.rightPixel);
        points_[i] = tr.point;
        valid_[i] = tr.valid ? 1 : 0;
    }
    out.report.timing.triangulationMs = msSince(t);

    // --- fitting --------------------------------------------------------------------------
    t = Clock::now();
    for (const MatchRun& run : match_.runs) {
        const size_t a = run.first, c = run.count;
        const std::span<const PointMatch> ms(match_.matches.data() + a, c);
        const size_t before = out.veins.veins.size();
        if (!fitter_.fit(ms, std::span<const cv::Vec3d>(points_.data() + a, c),
                         std::span<const uint8_t>(valid_.data() + a, c), out.veins,
                         std::span<cv::Vec3d>(fitted_.data() + a, c),
                         std::span<uint8_t>(inlier_.data() + a, c))) {
            std::fill(inlier_.begin() + static_cast<long>(a),
                      inlier_.begin() + static_cast<long>(a + c), 0);
            continue;
        }
        VeinCurve& v = out.veins.veins.back();
        v.leftBranch = run.leftBranch;
        v.rightBranch = run.rightBranch;
        for (size_t i = a; i < a + c; ++i)
            if (inlier_[i])
                veinOf_[i] = static_cast<int32_t>(before);
    }
    fitUnmeasured(out.unmeasured);
    out.report.timing.fittingMs = msSince(t);

    // --- depth below the skin -------------------------------------------------------------
    t = Clock::now();
    computeDepths(out.veins, useSkin);
    out.report.shallowVeins = dropShallowVeins(out.veins);
    out.report.timing.depthMs = msSince(t);
    for (size_t i = 0; i < n; ++i)
        out.report.pairs += inlier_[i] && match_.matches[i].measured ? 1 : 0;

    // --- tracking seeds -------------------------------------------------------------------
    seeds_.clear();
    for (size_t i = 0; i < n; ++i)
        if (inlier_[i] && match_.matches[i].measured)
            seeds_.push_back(
                {match_.matches[i].leftPixel, match_.matches[i].rightPixel, points_[i]});
    if (frame.leftImage && frame.rightImage && !frame.leftImage->empty() &&
        !frame.rightImage->empty()) {
        t = Clock::now();
        tracker_.start(*frame.leftImage, *frame.rightImage, seeds_);
        out.report.timing.trackingMs = msSince(t);
    } else {
        tracker_.stop();
    }
    last_ = out.veins; // vector assignment keeps last_'s capacity
    lastUnmeasured_ = out.unmeasured;
    haveLast_ = true;
    update(fullMs_, frame.segmentationMs + msSince(t0));
    return {};
}

Status VeinReconstructor::track(const cv::Mat& left, const cv::Mat& right, VeinFrame& out) {
    out.veins.clear();
    out.unmeasured.clear();
    out.report = {};
    out.report.mode = FrameMode::Tracked;
    if (!haveLast_ || !tracker_.active())
        return Error::failed("no reconstruction to track");
    geometry::RigidTransform motion;
    const Status s = tracker_.track(left, right, motion, out.report.track);
    out.report.timing.trackingMs = out.report.track.ms;
    out.report.trackedFrames = tracker_.framesSinceStart();
    update(trackMs_, out.report.track.ms);
    if (!s)
        return s;
    out.veins = last_;
    out.unmeasured = lastUnmeasured_;
    const cv::Matx33f R(motion.R);
    const cv::Vec3f tv(motion.t);
    for (VeinSet* set : {&out.veins, &out.unmeasured})
        for (VeinSample& v : set->samples) {
            v.position = R * v.position + tv;
            v.tangent = R * v.tangent;
        }
    return {};
}

void VeinReconstructor::fitUnmeasured(VeinSet& out) {
    const size_t n = match_.unmeasured.size();
    unmeasuredPoints_.resize(n);
    unmeasuredFitted_.resize(n);
    unmeasuredValid_.assign(n, 1);
    unmeasuredInlier_.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const PointMatch& m = match_.unmeasured[i];
        unmeasuredPoints_[i] = geometry_->pointFromDisparity(m.leftRect, m.disparity);
    }
    for (const MatchRun& run : match_.unmeasuredRuns) {
        const size_t a = run.first, c = run.count;
        if (fitter_.fit(std::span<const PointMatch>(match_.unmeasured.data() + a, c),
                        std::span<const cv::Vec3d>(unmeasuredPoints_.data() + a, c),
                        std::span<const uint8_t>(unmeasuredValid_.data() + a, c), out,
                        std::span<cv::Vec3d>(unmeasuredFitted_.data() + a, c),
                        std::span<uint8_t>(unmeasuredInlier_.data() + a, c)))
            out.veins.back().leftBranch = run.leftBranch;
    }
}

} // namespace vl::stereo
