// sequence_replay.cpp - see sequence_replay.h.
#include "tests/stereo/sequence_replay.h"

#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <unistd.h>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "daemon/service/overlay_pipeline_factory.h"
#include "daemon/service/skin_fit.h"
#include "daemon/service/skin_state_builder.h"
#include "pipeline/structured_light/skin_scanner.h"
#include "tests/support/test_support.h"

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
    cv::Mat1b drawn, lastDrawn, changed, either;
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
            fit.handOver(context);
        context.budgetMs = 1000;
        projectorFrame.setTo(cv::Scalar::all(0));
        auto r = (*pipeline)->process(*left, *right, context, projectorFrame);
        if (!r)
            return r.error().in("frame " + std::to_string(frame));
        const TruthIndex truth(gt.veins(index), lv->centrelines, rv->centrelines);
        out.push_back({frame, decoded, context.skinMatchesHand, *r,
                       evaluateProjector(gt, truth, projectorFrame, *footprint)});
        cv::cvtColor(projectorFrame, drawn, cv::COLOR_BGR2GRAY);
        cv::compare(drawn, 0, drawn, cv::CMP_GT);
        if (!lastDrawn.empty()) {
            cv::bitwise_xor(drawn, lastDrawn, changed);
            cv::bitwise_or(drawn, lastDrawn, either);
            if (const int n = cv::countNonZero(either); n > 0)
                out.back().changedShare = cv::countNonZero(changed) / static_cast<double>(n);
        }
        std::swap(drawn, lastDrawn);
    }
    return out;
}

Expected<std::vector<std::vector<ReplayedFrame>>>
renderAndReplay(const sim::CaptureSpec& spec, const std::vector<config::Config>& configs) {
    namespace fs = std::filesystem;
    const fs::path dir = test::scratchDir("sequence_" + std::to_string(spec.seed) + "_" +
                                          spec.motion + "_" + std::to_string(::getpid()));
    struct RemoveOnExit {
        fs::path dir;
        ~RemoveOnExit() {
            std::error_code ec;
            fs::remove_all(dir, ec);
        }
    } const remove{dir};
    const fs::path capDir = dir / "capture";
    if (Status s = sim::renderCapture(spec, capDir); !s)
        return s.error().in("rendering the sequence");
    auto sequence = openSimulatedCapture(capDir);
    if (!sequence)
        return sequence.error();
    std::vector<std::vector<ReplayedFrame>> out;
    for (const config::Config& config : configs) {
        auto skin = scanSkin(sequence->capture, sequence->rig, config);
        if (!skin)
            return skin.error().in("scanning the skin");
        auto replayed = replaySequence(*sequence, *skin, config);
        if (!replayed)
            return replayed.error();
        out.push_back(std::move(*replayed));
    }
    return out;
}

} // namespace vl::stereo_test
