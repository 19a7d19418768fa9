// sequence_replay.cpp - see sequence_replay.h.
#include "tests/stereo/sequence_replay.h"

#include <memory>

#include "daemon/service/overlay_pipeline_factory.h"
#include "daemon/service/skin_fit.h"
#include "daemon/service/skin_state_builder.h"
#include "pipeline/structured_light/skin_scanner.h"

namespace vl::stereo_test {

Expected<service::SkinState> scanSkin(const io::Capture& capture, const geometry::Rig& rig,
                                      const config::Config& config) {
    if (!capture.gray)
        return Error::badInput(capture.root.string() + ": no gray/ scan");
    auto l = io::loadGray(capture, io::View::Left);
    if (!l)
        return l.error();
    auto r = io::loadGray(capture, io::View::Right);
    if (!r)
        return r.error();
    structured_light::SkinScanner scanner(rig, *capture.gray, config.structuredLight);
    auto model = scanner.scan(*l, *r);
    if (!model)
        return model.error().in("skin scan");
    // As the daemon makes it (Runtime::decodeScan), on one thread.
    auto settings = service::SkinStateSettings::fromConfig(config);
    settings.threads = 1;
    return *service::buildSkinState(rig, *model, 1, settings);
}

Expected<std::vector<ReplayedFrame>> replaySequence(const SimulatedCapture& sequence,
                                                    const service::SkinState& skin,
                                                    const config::Config& config,
                                                    int skinFromFrame) {
    const io::Capture& capture = sequence.capture;
    const geometry::Rig& rig = sequence.rig;
    const sim::GroundTruth& gt = sequence.gt;
    auto pipeline = service::makeOverlayPipeline(rig, config);
    if (!pipeline)
        return pipeline.error();
    if (!rig.projector)
        return Error::badInput("replay: the rig has no projector");
    service::SkinFit fit(rig.left.size, (*pipeline)->usesScanPair());
    cv::Mat projectorFrame(rig.projector->size, CV_8UC3);
    std::vector<ReplayedFrame> out;
    for (size_t i = 0; i < capture.nirFrames.size(); ++i) {
        const int frame = capture.nirFrames[i];
        const int index = static_cast<int>(i); // the ground truth's frame
        auto left = io::loadNir(capture, io::View::Left, frame);
        if (!left)
            return left.error();
        auto right = io::loadNir(capture, io::View::Right, frame);
        if (!right)
            return right.error();
        auto lv = gt.view(io::View::Left, index);
        if (!lv)
            return lv.error();
        auto rv = gt.view(io::View::Right, index);
        if (!rv)
            return rv.error();
        auto footprint = gt.projectorVeinMask(index);
        if (!footprint)
            return footprint.error();
        fit.nirFrame(*left, *right);
        if (i == 0) // the scan is of frame 0's pose, right after it
            fit.scanStarted(skin.scanId);
        const bool decoded = index >= skinFromFrame;
        service::OverlayContext context;
        context.skin = decoded ? &skin : nullptr;
        context.skinMatchesHand = fit.judge(decoded ? skin.scanId : 0, *left);
        context.calibrationHolds = true;
        if (decoded)
            fit.handOverScanPair(context);
        context.budgetMs = 1000;
        projectorFrame.setTo(cv::Scalar::all(0));
        auto r = (*pipeline)->process(*left, *right, context, projectorFrame);
        if (!r)
            return r.error().in("frame " + std::to_string(frame));
        const TruthIndex truth(gt.veins(index), lv->centrelines, rv->centrelines);
        out.push_back({frame, decoded, context.skinMatchesHand, *r,
                       evaluateProjector(gt, truth, projectorFrame, *footprint)});
    }
    return out;
}

} // namespace vl::stereo_test
