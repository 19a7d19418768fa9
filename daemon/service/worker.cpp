// worker.cpp
#include "daemon/service/worker.h"

#include <string_view>

#include <spdlog/spdlog.h>

#include "hal/core/trigger_tag.h"

namespace vl::service {

Worker::Worker(FrameRing& left, FrameRing& right, OverlayRing& overlays,
               std::unique_ptr<OverlayPipeline> pipeline, const ScanPlan& plan, cv::Size frameSize,
               ScanProcessor* scans, const PatternTimeline& timeline,
               const PatternTimeline& litTimeline, const SkinStore& skin, RuntimeMetrics& metrics,
               ControlState& control, std::atomic<uint32_t>& frameSignal, hal::Clock& clock,
               const WorkerSettings& settings)
    : left_(left)
    , right_(right)
    , overlays_(overlays)
    , pipeline_(std::move(pipeline))
    , scan_(plan, frameSize, settings.motionThresholdPx)
    , scans_(scans)
    , timeline_(timeline)
    , lit_(litTimeline)
    , skin_(skin)
    , skinFit_(frameSize, pipeline_ && pipeline_->usesScanPair())
    , metrics_(metrics)
    , control_(control)
    , frameSignal_(frameSignal)
    , clock_(clock)
    , pairer_(settings.pairToleranceNs)
    , motion_(frameSize)
    , budgetMs_(settings.budgetMs)
    , motionThresholdPx_(settings.motionThresholdPx)
    , handFraction_(settings.handFraction)
    , readoutNs_(settings.readoutNs) {}

Worker::~Worker() {
    stop();
}

void Worker::start() {
    stop_ = false;
    thread_ = std::thread([this] { run(); });
}

void Worker::stop() {
    if (!thread_.joinable())
        return;
    stop_ = true;
    frameSignal_.fetch_add(1, std::memory_order_release);
    frameSignal_.notify_all();
    thread_.join();
}

void Worker::setSettings(const WorkerSettings& s) {
    budgetMs_ = s.budgetMs;
    motionThresholdPx_ = s.motionThresholdPx;
    handFraction_ = s.handFraction;
    readoutNs_ = s.readoutNs;
}

void Worker::run() {
    while (!stop_.load(std::memory_order_relaxed)) {
        const uint32_t signal = frameSignal_.load(std::memory_order_acquire);
        if (!pairer_.next(left_, right_)) {
            const PairingCounters& c = pairer_.counters();
            metrics_.unpaired.store(c.unpairedLeft + c.unpairedRight, std::memory_order_relaxed);
            if (!stop_.load(std::memory_order_relaxed))
                frameSignal_.wait(signal, std::memory_order_acquire);
            continue;
        }
        submitPendingScan();
        const hal::FrameSlot& l = left_.peek(0);
        const hal::FrameSlot& r = right_.peek(0);
        hal::TriggerTag tag = hal::TriggerTag::decode(l.meta.triggerTag);
        if (tag.kind == hal::TriggerTag::Kind::None) {
            handleFreeRunning(l, r);
            pairer_.finish(left_, right_);
            continue;
        }
        if (tag.kind == hal::TriggerTag::Kind::Pattern ||
            tag.kind == hal::TriggerTag::Kind::Check) {
            // Both views of a scan frame come from the same trigger; a pair made of two
            // different patterns (a lost trigger on one side) is useless for decoding.
            if (r.meta.triggerTag == l.meta.triggerTag)
                handleScanFrame(tag, l, r);
        } else
            handleNir(l, r);
        pairer_.finish(left_, right_);

        const PairingCounters& c = pairer_.counters();
        metrics_.pairs.store(c.pairs, std::memory_order_relaxed);
        metrics_.pairsDropped.store(c.dropped, std::memory_order_relaxed);
        metrics_.unpaired.store(c.unpairedLeft + c.unpairedRight, std::memory_order_relaxed);
    }
}

void Worker::submitPendingScan() {
    if (pendingScan_ == 0 || !scans_->submit(scan_.images()))
        return;
    metrics_.scansAcquired.fetch_add(1, std::memory_order_relaxed);
    spdlog::info("scan {}: handed to the decoder", pendingScan_);
    pendingScan_ = 0;
}

void Worker::handleFreeRunning(const hal::FrameSlot& l, const hal::FrameSlot& r) {
    // What the projector showed during the exposure decides what the frame is.
    const int64_t readout = readoutNs_.load(std::memory_order_relaxed);
    const auto end = [&](const hal::FrameSlot& f) {
        return f.meta.timestampNs + int64_t{f.meta.exposureUs} * hal::kNsPerUs + readout;
    };
    if (control_.mode.load(std::memory_order_relaxed) != Mode::Scan) {
        if (l.meta.timestampNs < control_.nirValidFromNs.load(std::memory_order_relaxed))
            return; // exposed while the LEDs were switching
        if (lit_.overlaps(l.meta.timestampNs, end(l)) ||
            lit_.overlaps(r.meta.timestampNs, end(r))) {
            metrics_.nirFramesLitByProjector.fetch_add(1, std::memory_order_relaxed);
            return; // the projector's overlay reached this exposure: never analyse it
        }
        handleNir(l, r);
        return;
    }
    const auto ml = timeline_.lookup(l.meta.timestampNs, end(l));
    const auto mr = timeline_.lookup(r.meta.timestampNs, end(r));
    if (!ml || !mr || ml->kind != mr->kind || ml->pattern != mr->pattern || ml->scan != mr->scan)
        return; // exposed across a pattern change: useless for decoding
    hal::TriggerTag tag;
    tag.kind = ml->kind;
    tag.pattern = ml->pattern;
    tag.scan = ml->scan;
    handleScanFrame(tag, l, r);
}

void Worker::handleNir(const hal::FrameSlot& left, const hal::FrameSlot& right) {
    const int64_t t0 = clock_.nowNs();
    control_.lastPairNs.store(t0, std::memory_order_relaxed);

    const tracking::GlobalMotion m = motion_.update(left.image);
    // The hand counts as gone only after a few frames without it: one odd frame (a blink of
    // the LEDs, a frame exposed across a mode change) must not blank the projector.
    if (m.handFraction >= handFraction_.load(std::memory_order_relaxed))
        framesWithoutHand_ = 0;
    else
        ++framesWithoutHand_;
    const bool hand = framesWithoutHand_ < kHandAbsentFrames;
    control_.handPresent.store(hand, std::memory_order_relaxed);
    metrics_.handPresent.store(hand, std::memory_order_relaxed);
    if (m.valid) {
        control_.motionPx.store(m.magnitudePx, std::memory_order_relaxed);
        control_.motionAtNs.store(left.meta.timestampNs, std::memory_order_release);
        metrics_.motionPx.store(m.magnitudePx, std::memory_order_relaxed);
    }

    // Overlays are made in NIR mode only; in BLANK the pair still feeds motion and hand
    // presence so that the scheduler sees the hand arrive.
    if (control_.mode.load(std::memory_order_relaxed) != Mode::Nir || !hand || !pipeline_)
        return;
    skinFit_.nirFrame(left.image, right.image);
    OverlayFrame* out = overlays_.tryAcquire();
    if (!out) {
        metrics_.overlayRingFull.fetch_add(1, std::memory_order_relaxed);
        return;
    }
    // The newest skin scan, and whether the hand is still where it was scanned; when it is
    // not, the scheduler scans again once the hand rests - unless a newer scan is already on
    // its way to the decoder or in it (on a busy machine decoding takes longer than
    // rescan_after_move_s, and scans must not pile up behind one another). Read before the
    // skin, so that a skin published since is seen.
    const bool scanInFlight = pendingScan_ != 0 || (scans_ && scans_->decoding());
    const std::shared_ptr<const SkinState> skin = skin_.load();
    const bool skinMatches = skinFit_.judge(skin ? skin->scanId : 0, left.image);
    control_.skinStale.store(skin && !skinMatches && !scanInFlight, std::memory_order_relaxed);
    metrics_.skinFit.store(!skin ? 0 : skinMatches ? 1 : 2, std::memory_order_relaxed);
    const double budget = budgetMs_.load(std::memory_order_relaxed);
    OverlayContext context;
    context.budgetMs = budget - static_cast<double>(clock_.nowNs() - t0) * 1e-6;
    context.captureNs = left.meta.timestampNs;
    context.skin = skin.get();
    context.skinMatchesHand = skin && skinMatches;
    context.calibrationHolds = control_.calibrationHolds.load(std::memory_order_relaxed);
    if (skin)
        skinFit_.handOver(context);
    auto r = pipeline_->process(left.image, right.image, context, out->image);
    const int64_t t1 = clock_.nowNs();
    metrics_.workerUs.record(static_cast<double>(t1 - t0) * 1e-3);
    metrics_.processed.fetch_add(1, std::memory_order_relaxed);
    if (static_cast<double>(t1 - t0) * 1e-6 > budget)
        metrics_.budgetOverruns.fetch_add(1, std::memory_order_relaxed);
    if (!r) {
        metrics_.pipelineErrors.fetch_add(1, std::memory_order_relaxed);
        spdlog::warn("worker: {}: {}", pipeline_->name(), r.error().message);
        return; // the slot is not committed: the last good overlay ages out and blanks
    }
    if (r->withheld)
        metrics_.overlayWithheld.fetch_add(1, std::memory_order_relaxed);
    else if (r->fallback)
        metrics_.fallbackPlane.fetch_add(1, std::memory_order_relaxed);
    else if (r->tracked) {
        metrics_.stereoTracked.fetch_add(1, std::memory_order_relaxed);
        if (r->offScan)
            metrics_.stereoOffScan.fetch_add(1, std::memory_order_relaxed);
        if (r->fromScanPair)
            metrics_.stereoFromScanPair.fetch_add(1, std::memory_order_relaxed);
    } else if (r->stereo)
        metrics_.stereoFull.fetch_add(1, std::memory_order_relaxed);
    if (r->steady)
        metrics_.stereoSteady.fetch_add(1, std::memory_order_relaxed);
    if (r->followed)
        metrics_.fallbackFollowed.fetch_add(1, std::memory_order_relaxed);
    // Say when the overlay changes how it is drawn, not on every frame, and at most once a
    // second: a borderline frame stream that flips between 3D and 2D must not flood the log
    // (the counters have every frame; the log catches up with the state within a second).
    static constexpr const char* kOffScan = "(the 3D veins followed off the scan)";
    const char* reason = r->fallback || r->withheld ? r->fallbackReason
                         : r->offScan               ? kOffScan
                                                    : "";
    if (std::string_view(reason) != fallbackReason_ && t1 - overlayLogNs_ >= 1'000'000'000) {
        overlayLogNs_ = t1;
        if (r->withheld)
            spdlog::warn("worker: {}: nothing is shown: {}", pipeline_->name(), reason);
        else if (r->offScan)
            spdlog::info("worker: {}: the 3D veins follow the hand off its skin scan (tracked)",
                         pipeline_->name());
        else if (*reason)
            spdlog::warn("worker: {}: the 2D overlay is shown: {}", pipeline_->name(), reason);
        else if (r->stereo)
            spdlog::info("worker: {}: the 3D veins are shown", pipeline_->name());
        fallbackReason_ = reason;
    }
    out->captureNs = left.meta.timestampNs;
    out->readyNs = t1;
    out->veins = r->veinsFound;
    overlays_.commit();
}

void Worker::handleScanFrame(const hal::TriggerTag& tag, const hal::FrameSlot& left,
                             const hal::FrameSlot& right) {
    skinFit_.scanStarted(tag.scan);
    if (pendingScan_ != 0 && tag.scan != pendingScan_) {
        // A newer scan begins and will overwrite the images still waiting to be handed over.
        metrics_.scansFailed.fetch_add(1, std::memory_order_relaxed);
        spdlog::warn("scan {}: dropped, the previous scan was still being decoded when scan {} "
                     "began",
                     pendingScan_, tag.scan);
        pendingScan_ = 0;
    }
    const ScanCollector::Event e =
        scan_.accept(tag, left.image, right.image, left.meta.timestampNs);
    if (e == ScanCollector::Event::None)
        return;
    uint64_t outcome = kScanAcquired;
    if (e == ScanCollector::Event::Abandoned) {
        outcome = kScanAbandoned;
        metrics_.scansAbandoned.fetch_add(1, std::memory_order_relaxed);
        spdlog::info("scan {}: abandoned, the hand moved {:.1f} px during it", tag.scan,
                     scan_.lastCheckMotionPx());
    } else {
        ScanImages& images = scan_.images();
        metrics_.lastScanAcquisitionMs.store(
            static_cast<double>(images.lastFrameNs - images.firstFrameNs) * 1e-6,
            std::memory_order_relaxed);
        if (!scans_) {
            outcome = kScanFailed;
            metrics_.scansFailed.fetch_add(1, std::memory_order_relaxed);
            spdlog::warn("scan {}: acquired but there is no decoder", tag.scan);
        } else if (scans_->submit(images)) {
            metrics_.scansAcquired.fetch_add(1, std::memory_order_relaxed);
        } else {
            // The previous scan is still being decoded or recorded: its recording gives way
            // (this scan replaces it), and this one is handed over once the decoder is free.
            scans_->supersede();
            pendingScan_ = tag.scan;
            spdlog::info("scan {}: acquired, waiting for the previous scan's decoding", tag.scan);
        }
    }
    control_.scanEvent.store(static_cast<uint64_t>(tag.scan) << 8 | outcome,
                             std::memory_order_release);
}

} // namespace vl::service
