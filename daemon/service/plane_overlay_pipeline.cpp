// plane_overlay_pipeline.cpp
#include "daemon/service/plane_overlay_pipeline.h"

#include <chrono>

#include "daemon/service/skin_state.h"

namespace vl::service {

PlaneOverlayPipeline::PlaneOverlayPipeline(const segmentation::SegmentationParams& params,
                                           render::PlaneWarp warp)
    : segmenter_(params)
    , warp_(std::move(warp)) {
    scratch_.create(warp_.projectorSize, CV_8UC1);
}

Expected<OverlayResult> PlaneOverlayPipeline::process(const cv::Mat& left, const cv::Mat&,
                                                      const OverlayContext& context,
                                                      cv::Mat& projectorFrame) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
        if (auto s = segmenter_.run(left, cv::Mat(), result_); !s)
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
    OverlayResult r;
    try {
        const render::PlaneWarp* warp = &warp_;
        if (context.skin) {
            if (context.skinMatchesHand && context.skin->surfaceWarp)
                warp = context.skin->surfaceWarp.get();
            else if (context.skin->planeWarp)
                warp = context.skin->planeWarp.get();
        }
        render::drawWarped(*warp, left.mask, cv::Scalar(0, 255, 0), scratch_, projectorFrame);
        r.veinsFound = !left.graph.branches.empty();
    } catch (const cv::Exception& e) {
        return Error::failed(std::string("2d overlay: ") + e.what());
    }
    r.elapsedMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

} // namespace vl::service
