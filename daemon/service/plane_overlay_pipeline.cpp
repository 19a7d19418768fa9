// plane_overlay_pipeline.cpp
#include "daemon/service/plane_overlay_pipeline.h"

#include <algorithm>
#include <chrono>

#include "daemon/service/skin_state.h"

namespace vl::service {

PlaneOverlayPipeline::PlaneOverlayPipeline(const segmentation::SegmentationParams& params,
                                           render::PlaneWarp warp,
                                           const render::CenterlineBandParams& band,
                                           double followMaxShiftPx)
    : segmenter_(params)
    , warp_(std::move(warp))
    , band_(band)
    , followMaxShiftPx_(followMaxShiftPx) {}

Expected<OverlayResult> PlaneOverlayPipeline::process(const cv::Mat& left, const cv::Mat&,
                                                      const OverlayContext& context,
                                                      cv::Mat& projectorFrame) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!warpFor(context))
        return withheld(projectorFrame); // not worth segmenting
    try {
        // The band needs only the graph: the run then skips the refinement and the maps.
        if (auto s = segmenter_.run(left, cv::Mat(), result_, {.mask = drawsMask()}); !s)
            return s.error();
    } catch (const cv::Exception& e) {
        return Error::failed(std::string("2d overlay: ") + e.what());
    }
    auto r = draw(result_, context, projectorFrame);
    if (r)
        r->elapsedMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
    return r;
}

Expected<OverlayResult> PlaneOverlayPipeline::draw(const segmentation::SegmentationResult& left,
                                                   const OverlayContext& context,
                                                   cv::Mat& projectorFrame) {
    const auto t0 = std::chrono::steady_clock::now();
    const render::PlaneWarp* warp = warpFor(context);
    if (!warp)
        return withheld(projectorFrame);
    OverlayResult r;
    try {
        if (drawsMask()) {
            render::drawWarped(*warp, left.mask, cv::Scalar(0, 255, 0), scratch_, projectorFrame);
        } else {
            render::drawCenterlineBand(left.graph, band_, bandImage_);
            render::drawWarped(*warp, bandImage_, cv::Scalar(0, 255, 0), scratch_, projectorFrame);
        }
        r.followed =
            !context.skinMatchesHand && context.skin && warp == context.skin->surfaceWarp.get();
        r.veinsFound = std::any_of(left.graph.branches.begin(), left.graph.branches.end(),
                                   [](const auto& b) { return !b.faint; });
    } catch (const cv::Exception& e) {
        return Error::failed(std::string("2d overlay: ") + e.what());
    }
    r.elapsedMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

bool PlaneOverlayPipeline::skinFollowsHand(const OverlayContext& context) const {
    return followMaxShiftPx_ > 0 && context.calibrationHolds && context.handShiftPx &&
           cv::norm(*context.handShiftPx) <= followMaxShiftPx_;
}

const render::PlaneWarp* PlaneOverlayPipeline::warpFor(const OverlayContext& context) const {
    if (context.skin && context.skin->surfaceWarp &&
        (context.skinMatchesHand || skinFollowsHand(context)))
        return context.skin->surfaceWarp.get();
    if (!context.calibrationHolds)
        return nullptr;
    if (context.skin && context.skin->planeWarp)
        return context.skin->planeWarp.get();
    return &warp_;
}

OverlayResult PlaneOverlayPipeline::withheld(cv::Mat& projectorFrame) {
    projectorFrame.setTo(cv::Scalar::all(0));
    OverlayResult r;
    r.withheld = true;
    r.fallbackReason = "the calibration does not hold and the hand is not on a scanned skin";
    return r;
}

} // namespace vl::service
