// stereo_overlay_pipeline.cpp
#include "daemon/service/stereo_overlay_pipeline.h"

#include <chrono>
#include <utility>

#include <spdlog/spdlog.h>

#include "daemon/service/skin_state.h"

namespace vl::service {
namespace {
double msSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

struct AbandonOnExit {
    SegmentationThread& thread;
    ~AbandonOnExit() { thread.abandon(); }
};
} // namespace

Expected<std::unique_ptr<StereoOverlayPipeline>> StereoOverlayPipeline::create(
    const geometry::Rig& rig, const segmentation::SegmentationParams& segmentation,
    const stereo::StereoParams& stereo, int minPairs, int threads, const SteadySettings& steady,
    std::unique_ptr<PlaneOverlayPipeline> fallback) {
    if (!fallback)
        return Error::badInput("stereo overlay: no 2D fallback pipeline");
    auto projector = render::VeinProjector::create(rig);
    if (!projector)
        return projector.error().in("stereo overlay");
    return std::make_unique<StereoOverlayPipeline>(rig, segmentation, stereo, minPairs, threads,
                                                   steady, std::move(*projector),
                                                   std::move(fallback));
}

StereoOverlayPipeline::StereoOverlayPipeline(const geometry::Rig& rig,
                                             const segmentation::SegmentationParams& segmentation,
                                             const stereo::StereoParams& stereo, int minPairs,
                                             int threads, const SteadySettings& steady,
                                             render::VeinProjector projector,
                                             std::unique_ptr<PlaneOverlayPipeline> fallback)
    : leftSegmenter_(segmentation)
    , right_(segmentation, segmentation::SegmentationOutputs{.mask = false}, threads >= 2)
    , reconstructor_(rig, stereo)
    , projector_(std::move(projector))
    , fallback_(std::move(fallback))
    , steady_(steady.frames)
    , steadyMaxShiftPx_(steady.maxShiftPx)
    , minPairs_(minPairs) {}

Expected<OverlayResult> StereoOverlayPipeline::fallBack(const char* reason, bool leftSegmented,
                                                        const cv::Mat& left, const cv::Mat& right,
                                                        const OverlayContext& context,
                                                        cv::Mat& projectorFrame) {
    // The 3D path segments the left view without its mask; a 2D overlay that draws the mask
    // renders it now (the band needs only the graph).
    if (leftSegmented && fallback_->drawsMask())
        if (Status s = leftSegmenter_.renderMaps(cv::Mat(), {.mask = true}, segLeft_); !s)
            return s.error().in("left view");
    auto r = leftSegmented ? fallback_->draw(segLeft_, context, projectorFrame)
                           : fallback_->process(left, right, context, projectorFrame);
    if (r && !r->withheld) { // a withheld frame keeps its own reason
        r->fallback = true;
        r->fallbackReason = reason;
    }
    return r;
}

std::optional<OverlayResult> StereoOverlayPipeline::followOffScan(const cv::Mat& left,
                                                                  const cv::Mat& right,
                                                                  cv::Mat& projectorFrame) {
    if (!reconstructor_.canFollowOffScan())
        return std::nullopt;
    const auto t0 = std::chrono::steady_clock::now();
    OverlayResult r;
    try {
        if (const Status s = reconstructor_.track(left, right, frame_); !s) {
            spdlog::debug("stereo overlay: the veins are lost off the scan: {}", s.error().message);
            return std::nullopt; // the 2D overlay until the next scan
        }
        // The veins keep their depths: a rigid motion moves the skin with them.
        const render::ProjectionStats drawn =
            projector_.draw(frame_.veins, projectorFrame, &frame_.unmeasured);
        r.veinsFound = drawn.veins > 0;
    } catch (const cv::Exception& e) {
        spdlog::debug("stereo overlay (tracking off the scan): {}", e.what());
        return std::nullopt;
    }
    r.stereo = true;
    r.tracked = true;
    r.offScan = true;
    r.elapsedMs = msSince(t0);
    last3d_ = true;
    return r;
}

void StereoOverlayPipeline::adoptSkin(const SkinState& skin) {
    if (haveSkin_ && skin.scanId == skinScanId_)
        return;
    reconstructor_.setSkin(skin.model); // once per scan (builds the prior)
    // The scan's shading maps (empty ones clear the last scan's). The right view's thread is
    // idle between frames.
    leftSegmenter_.setShading(skin.shading[0]);
    right_.setShading(skin.shading[1]);
    skinScanId_ = skin.scanId;
    haveSkin_ = true;
}

Expected<const char*> StereoOverlayPipeline::reconstructPair(const cv::Mat& left,
                                                             const cv::Mat& right,
                                                             bool& leftSegmented) {
    const auto ts = std::chrono::steady_clock::now();
    right_.start(right);
    // However this scope is left (an exception included), the right view's thread is done
    // reading `right` before the caller releases it; a no-op after wait().
    const AbandonOnExit settle{right_};
    const Status ls = leftSegmenter_.run(left, cv::Mat(), segLeft_, {.mask = false});
    const Status rs = right_.wait();
    if (!ls)
        return ls.error().in("left view");
    leftSegmented = true;
    if (!rs)
        return rs.error().in("right view");
    const segmentation::SegmentationResult& segRight = right_.result();
    // The tracker reads 8-bit frames; other formats reconstruct every frame.
    const bool trackable = left.type() == CV_8UC1 && right.type() == CV_8UC1;
    stereo::StereoFrame in;
    in.left = &segLeft_.graph;
    in.right = &segRight.graph;
    in.leftImage = trackable ? &left : nullptr;
    in.rightImage = trackable ? &right : nullptr;
    in.segmentationMs = msSince(ts);
    in.skinMatchesHand = true;
    if (!reconstructor_.reconstruct(in, frame_))
        return "the reconstruction failed";
    if (frame_.report.pairs < minPairs_)
        return "too few matched centreline points";
    return "";
}

std::optional<OverlayResult> StereoOverlayPipeline::followFromScan(const cv::Mat& left,
                                                                   const cv::Mat& right,
                                                                   const OverlayContext& context,
                                                                   cv::Mat& projectorFrame) {
    // Once per scan: it costs a full reconstruction and the tracking in one frame.
    if (!context.scanLeft || !context.scanRight || context.skin->scanId == scanPairTried_)
        return std::nullopt;
    scanPairTried_ = context.skin->scanId;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        adoptSkin(*context.skin);
        bool leftSegmented = false; // segLeft_ holds the scan's pair, not this frame's
        auto rebuilt = reconstructPair(*context.scanLeft, *context.scanRight, leftSegmented);
        if (!rebuilt || **rebuilt) {
            spdlog::debug("stereo overlay: no 3D veins at scan {}: {}", scanPairTried_,
                          rebuilt ? *rebuilt : rebuilt.error().message.c_str());
            return std::nullopt;
        }
        // The tracker starts its search where the worker's global shift puts the hand.
        if (context.handShiftPx)
            reconstructor_.expectShift(*context.handShiftPx);
    } catch (const cv::Exception& e) {
        spdlog::debug("stereo overlay (the scan's own pair): {}", e.what());
        return std::nullopt;
    }
    auto r = followOffScan(left, right, projectorFrame);
    if (r) {
        r->fromScanPair = true;
        r->elapsedMs = msSince(t0);
    }
    spdlog::debug("stereo overlay: scan {}'s veins {} from its own pair ({:.1f} ms)",
                  scanPairTried_, r ? "followed" : "not followed", msSince(t0));
    return r;
}

Expected<OverlayResult> StereoOverlayPipeline::process(const cv::Mat& left, const cv::Mat& right,
                                                       const OverlayContext& context,
                                                       cv::Mat& projectorFrame) {
    auto r = draw(left, right, context, projectorFrame);
    if (!r) {
        steady_.reset();
        return r;
    }
    holdSteady(*r, context, projectorFrame);
    return r;
}

void StereoOverlayPipeline::holdSteady(OverlayResult& r, const OverlayContext& context,
                                       cv::Mat& projectorFrame) {
    if (!steady_.enabled())
        return;
    // Only frames drawn from the 3D veins of one scan on a hand that has not moved since the
    // vote's first frame show the veins at the same place on the skin.
    const bool resting = r.stereo && !r.offScan && r.veinsFound && context.skin &&
                         context.skinMatchesHand && context.handShiftPx;
    if (!resting) {
        steady_.reset();
        return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const cv::Point2d shift = *context.handShiftPx;
    if (steady_.held() > 0 && (context.skin->scanId != steadyScanId_ ||
                               cv::norm(shift - steadyOrigin_) > steadyMaxShiftPx_))
        steady_.reset();
    if (steady_.held() == 0) {
        steadyOrigin_ = shift;
        steadyScanId_ = context.skin->scanId;
    }
    try {
        steady_.apply(projectorFrame);
        r.steady = steady_.held() > 1; // the first frame is shown as drawn
    } catch (const cv::Exception& e) { // the frame stays as drawn
        spdlog::debug("stereo overlay (steady vote): {}", e.what());
        steady_.reset();
    }
    r.elapsedMs += msSince(t0);
}

Expected<OverlayResult> StereoOverlayPipeline::draw(const cv::Mat& left, const cv::Mat& right,
                                                    const OverlayContext& context,
                                                    cv::Mat& projectorFrame) {
    const auto t0 = std::chrono::steady_clock::now();
    // Set again once this frame is drawn from 3D; an error or a fallback leaves it false.
    const bool last3d = std::exchange(last3d_, false);
    if (!context.skin || !context.skin->model)
        return fallBack("no skin scan yet", false, left, right, context, projectorFrame);
    if (!context.calibrationHolds)
        return fallBack("the calibration does not hold (see the skin scan's log line)", false, left,
                        right, context, projectorFrame);
    if (!context.skinMatchesHand) {
        // Followed from a frame drawn in 3D just before: the tracker starts its search where
        // the last frame's motion put the veins, and after frames it did not see (a fallback)
        // they may be further than it reaches. Or, once, from the scan's own pair: a skin that
        // arrives when the hand has already moved (while its scan was decoded) has its veins
        // reconstructed where it was scanned and followed from there into this frame; the
        // tracker's checks then judge whether they reached it.
        if (auto followed = last3d ? followOffScan(left, right, projectorFrame)
                                   : followFromScan(left, right, context, projectorFrame))
            return *followed;
        return fallBack("the hand has moved since the skin scan", false, left, right, context,
                        projectorFrame);
    }
    OverlayResult r;
    bool leftSegmented = false;
    try {
        adoptSkin(*context.skin);
        bool tracked = false;
        if (reconstructor_.plan(context.budgetMs) == stereo::FrameMode::Tracked)
            tracked = reconstructor_.track(left, right, frame_).ok();
        if (!tracked) {
            auto rebuilt = reconstructPair(left, right, leftSegmented);
            if (!rebuilt)
                return rebuilt.error();
            if (**rebuilt)
                return fallBack(*rebuilt, true, left, right, context, projectorFrame);
        }
        const render::ProjectionStats drawn =
            projector_.draw(frame_.veins, projectorFrame, &frame_.unmeasured);
        r.veinsFound = drawn.veins > 0;
        r.stereo = true;
        r.tracked = tracked;
        last3d_ = true;
    } catch (const cv::Exception& e) {
        // Never across the worker's boundary; the 2D overlay may still draw this frame.
        spdlog::debug("stereo overlay: {}", e.what());
        return fallBack("an OpenCV error in the 3D path", leftSegmented, left, right, context,
                        projectorFrame);
    }
    r.elapsedMs = msSince(t0);
    return r;
}

} // namespace vl::service
