// The worker's side of a late skin (stop 35): a pipeline that asks for the scan's own NIR pair
// gets the pair taken just before the scan's first pattern, with the hand's shift since then,
// once that scan's skin is published and the hand has moved; a pipeline that does not ask gets
// none. The worker runs on its own thread here, fed through its rings (also under TSan).
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

#include <gtest/gtest.h>

#include "daemon/service/worker.h"
#include "hal/core/clock.h"
#include "hal/core/trigger_tag.h"
#include "pipeline/structured_light/gray_code_pattern.h"

namespace vl::service {
namespace {

const cv::Size kFrame(320, 256);

// A lit, textured hand whose content sits dx px right of where it is at 0 (`seed` varies the
// texture between the views).
cv::Mat hand(double dx, int seed) {
    cv::Mat m(kFrame, CV_8UC1, cv::Scalar(10));
    for (int y = 0; y < kFrame.height; ++y)
        for (int x = 0; x < kFrame.width; ++x) {
            const double u = x - dx, v = y;
            if (std::abs(u - 160) > 120 || std::abs(v - 128) > 100)
                continue;
            m.at<uint8_t>(y, x) =
                static_cast<uint8_t>(140 + 50 * std::sin(u * 0.09 + seed) * std::cos(v * 0.07) +
                                     30 * std::sin((u + v) * 0.04));
        }
    return m;
}

// What the worker handed over, frame by frame.
class RecordingPipeline final : public OverlayPipeline {
public:
    explicit RecordingPipeline(bool asks)
        : asks_(asks) {}
    [[nodiscard]] const char* name() const override { return "recording"; }
    [[nodiscard]] bool usesScanPair() const override { return asks_; }
    Expected<OverlayResult> process(const cv::Mat&, const cv::Mat&, const OverlayContext& context,
                                    cv::Mat& projectorFrame) override {
        {
            const std::lock_guard lock(mutex_);
            Seen s;
            s.skinId = context.skin ? context.skin->scanId : 0;
            s.skinMatches = context.skinMatchesHand;
            if (context.scanLeft)
                s.scanLeft = context.scanLeft->clone();
            if (context.scanRight)
                s.scanRight = context.scanRight->clone();
            s.shift = context.handShiftPx;
            last_ = s;
        }
        frames_.fetch_add(1);
        projectorFrame.setTo(cv::Scalar::all(0));
        return OverlayResult{};
    }
    struct Seen {
        uint32_t skinId = 0;
        bool skinMatches = false;
        cv::Mat scanLeft, scanRight;
        std::optional<cv::Point2d> shift;
    };
    [[nodiscard]] Seen last() const {
        const std::lock_guard lock(mutex_);
        return last_;
    }
    std::atomic<int> frames_{0};

private:
    bool asks_;
    mutable std::mutex mutex_;
    Seen last_;
};

struct WorkerRig {
    explicit WorkerRig(bool asks)
        : layout({160, 90}, 4)
        , plan(layout) {
        auto p = std::make_unique<RecordingPipeline>(asks);
        pipeline = p.get();
        control.mode.store(Mode::Nir);
        worker = std::make_unique<Worker>(left, right, overlays, std::move(p), plan, kFrame,
                                          nullptr, timeline, lit, skin, metrics, control, signal,
                                          hal::MonotonicClock::instance(), WorkerSettings{});
        worker->start();
    }
    ~WorkerRig() { worker->stop(); }

    // One stereo pair into the rings; waits until the worker has paired it.
    void push(const cv::Mat& l, const cv::Mat& r, hal::TriggerTag tag) {
        timeNs += 33 * hal::kNsPerMs;
        for (auto [ring, image] : {std::pair{&left, &l}, std::pair{&right, &r}}) {
            hal::FrameSlot* slot = ring->tryAcquire();
            ASSERT_NE(slot, nullptr);
            image->copyTo(slot->image);
            slot->meta.sequence = ++sequence;
            slot->meta.timestampNs = timeNs;
            slot->meta.exposureUs = 4000;
            slot->meta.triggerTag = tag.encode();
            ring->commit();
        }
        const uint64_t wanted = ++pushed;
        signal.fetch_add(1, std::memory_order_release);
        signal.notify_all();
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (metrics.pairs.load() < wanted && std::chrono::steady_clock::now() < until)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        ASSERT_GE(metrics.pairs.load(), wanted) << "the worker did not take the pair";
    }
    void pushNir(double dx) {
        hal::TriggerTag tag;
        tag.kind = hal::TriggerTag::Kind::Nir;
        push(hand(dx, 0), hand(dx, 1), tag);
    }

    structured_light::GrayCodeLayout layout;
    ScanPlan plan;
    Worker::FrameRing left{8, [](hal::FrameSlot& s) { s.image.create(kFrame, CV_8UC1); }};
    Worker::FrameRing right{8, [](hal::FrameSlot& s) { s.image.create(kFrame, CV_8UC1); }};
    Worker::OverlayRing overlays{64, [](OverlayFrame& f) { f.image.create(90, 160, CV_8UC3); }};
    PatternTimeline timeline, lit;
    SkinStore skin;
    RuntimeMetrics metrics;
    ControlState control;
    std::atomic<uint32_t> signal{0};
    RecordingPipeline* pipeline = nullptr;
    std::unique_ptr<Worker> worker;
    int64_t timeNs = 1'000 * hal::kNsPerMs;
    uint64_t sequence = 0, pushed = 0;
};

// The hand rests at 0 (the last NIR pair before the scan), the scan's first pattern arrives,
// the hand moves 14 px, then the scan's skin is published.
void lateSkin(WorkerRig& w) {
    for (int i = 0; i < 3; ++i)
        w.pushNir(0);
    hal::TriggerTag pattern;
    pattern.kind = hal::TriggerTag::Kind::Pattern;
    pattern.scan = 7;
    w.push(hand(0, 0), hand(0, 1), pattern);
    for (int i = 0; i < 2; ++i)
        w.pushNir(7 * (i + 1));
    auto state = std::make_shared<SkinState>();
    state->scanId = 7;
    w.skin.publish(state);
    w.pushNir(14);
}

TEST(WorkerScanPair, ALateSkinComesWithThePairTakenJustBeforeItsScan) {
    WorkerRig w(true);
    lateSkin(w);
    const RecordingPipeline::Seen seen = w.pipeline->last();
    EXPECT_EQ(seen.skinId, 7u);
    EXPECT_FALSE(seen.skinMatches) << "the hand has moved 14 px since the scan";
    ASSERT_FALSE(seen.scanLeft.empty());
    ASSERT_FALSE(seen.scanRight.empty());
    EXPECT_EQ(cv::norm(seen.scanLeft, hand(0, 0), cv::NORM_INF), 0.0) << "the pre-scan left view";
    EXPECT_EQ(cv::norm(seen.scanRight, hand(0, 1), cv::NORM_INF), 0.0) << "the pre-scan right view";
    ASSERT_TRUE(seen.shift.has_value());
    EXPECT_NEAR(seen.shift->x, 14.0, 2.0);
    EXPECT_NEAR(seen.shift->y, 0.0, 2.0);
}

TEST(WorkerScanPair, APipelineThatDoesNotAskGetsNoPair) {
    WorkerRig w(false);
    lateSkin(w);
    const RecordingPipeline::Seen seen = w.pipeline->last();
    EXPECT_EQ(seen.skinId, 7u);
    EXPECT_TRUE(seen.scanLeft.empty());
    EXPECT_TRUE(seen.scanRight.empty());
}

} // namespace
} // namespace vl::service
