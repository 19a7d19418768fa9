// plane_overlay_pipeline.cpp
#include "daemon/service/plane_overlay_pipeline.h"

#include <chrono>

namespace vl::service {

PlaneOverlayPipeline::PlaneOverlayPipeline(cv::Size frameSize, render::PlaneWarp warp)
    : detector_(frameSize)
    , warp_(std::move(warp)) {
    scratch_.create(warp_.projectorSize, CV_8UC1);
}

Expected<OverlayResult> PlaneOverlayPipeline::process(const cv::Mat& left, const cv::Mat&, double,
                                                      cv::Mat& projectorFrame) {
    const auto t0 = std::chrono::steady_clock::now();
    OverlayResult r;
    try {
        const cv::Mat& mask = detector_.detect(left);
        render::drawWarped(warp_, mask, cv::Scalar(0, 255, 0), scratch_, projectorFrame);
        r.veinsFound = cv::countNonZero(scratch_) > 0;
    } catch (const cv::Exception& e) {
        return Error::failed(std::string("2d overlay: ") + e.what());
    }
    r.elapsedMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

} // namespace vl::service
