// camera.sync = "free": cameras that expose on their own clock. The output thread must keep
// every refresh that overlaps an exposure dark (predicted from the frames' timestamps), still
// show the overlay in between, and assign scan frames to patterns through the timeline.
#include <thread>

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include "tests/runtime/runtime_harness.h"

namespace vl::test {
namespace {

using namespace std::chrono_literals;

// Exposes every `period` from `firstNs` on, regardless of triggers.
class FreeCamera final : public hal::Camera {
public:
    FreeCamera(cv::Size size, hal::Clock& clock, int64_t firstNs, int64_t periodNs)
        : size_(size)
        , clock_(clock)
        , next_(firstNs)
        , period_(periodNs) {
        image_.create(size, CV_8UC1);
        for (int y = 0; y < size.height; ++y)
            for (int x = 0; x < size.width; ++x)
                image_.at<uint8_t>(y, x) =
                    static_cast<uint8_t>(150 + 40 * std::sin(x * 0.05) + 30 * std::cos(y * 0.07));
        windows_.reserve(10000);
    }
    [[nodiscard]] std::string describe() const override { return "free camera"; }
    [[nodiscard]] cv::Size size() const override { return size_; }
    Status start(const hal::ExposureSettings& s) override {
        exposureUs_ = s.exposureUs;
        return {};
    }
    void stop() override {}
    Status setExposure(const hal::ExposureSettings& s) override {
        exposureUs_ = s.exposureUs;
        return {};
    }
    Expected<hal::CaptureStatus> capture(hal::FrameSlot& out, std::chrono::milliseconds) override {
        const int64_t start = next_;
        const int64_t end = start + int64_t{exposureUs_.load()} * 1000;
        next_ += period_;
        clock_.sleepUntil(end + 2'000'000); // readout
        if (interrupted_.exchange(false))
            return hal::CaptureStatus::Interrupted;
        image_.copyTo(out.image);
        out.meta.sequence = ++seq_;
        out.meta.timestampNs = start;
        out.meta.exposureUs = exposureUs_;
        out.meta.triggerTag = 0;
        std::lock_guard lock(mutex_);
        if (windows_.size() < windows_.capacity())
            windows_.emplace_back(start, end);
        return hal::CaptureStatus::Frame;
    }
    void interrupt() override { interrupted_ = true; }
    std::vector<std::pair<int64_t, int64_t>> windows() const {
        std::lock_guard lock(mutex_);
        return windows_;
    }

private:
    cv::Size size_;
    hal::Clock& clock_;
    int64_t next_;
    int64_t period_;
    cv::Mat image_;
    std::atomic<int> exposureUs_{6000};
    std::atomic<bool> interrupted_{false};
    uint64_t seq_ = 0;
    mutable std::mutex mutex_;
    std::vector<std::pair<int64_t, int64_t>> windows_;
};

TEST(FreeRunning, ProjectorStaysDarkDuringEveryExposureAndScansStillWork) {
    spdlog::set_level(spdlog::level::warn);
    hal::Clock& clock = hal::MonotonicClock::instance();
    config::Config c = harnessConfig();
    c.camera.sync = "free";
    c.camera.nirExposureUs = 6000;
    c.camera.scanExposureUs = 6000;
    c.schedule.scanOnStart = true;
    c.schedule.stillMs = 600;
    const cv::Size cam(320, 256), proj(160, 90);
    service::Backends b;
    // The cameras' phase is fixed against the display's vblanks (its pacer starts at its
    // creation): exposures at +3.0 and +3.5 ms of every other refresh, so the refresh between
    // is free for the overlay. (A phase taken from the clock after building the cameras made
    // the free refresh depend on how long their construction took: none under ASan.)
    auto d = std::make_unique<RecordingDisplay>(clock, proj, 60.0);
    const int64_t vblank0 = clock.nowNs();
    auto l = std::make_unique<FreeCamera>(cam, clock, vblank0 + 3'000'000, 33'333'333);
    auto r = std::make_unique<FreeCamera>(cam, clock, vblank0 + 3'500'000, 33'333'333);
    FreeCamera* left = l.get();
    RecordingDisplay* display = d.get();
    b.left = std::move(l);
    b.right = std::move(r);
    b.display = std::move(d);
    b.calibrated = true;
    b.scanLayout = structured_light::GrayCodeLayout(proj, 8);
    auto pipeline = std::make_unique<FixedOverlayPipeline>();
    FixedOverlayPipeline* fixed = pipeline.get();
    service::Runtime rt(std::move(b), std::move(pipeline), c, clock);
    rt.start();
    for (int i = 0; i < 120 && rt.metrics().scansAcquired.load() == 0; ++i)
        std::this_thread::sleep_for(50ms);
    // Back in NIR, overlays between the exposures. How soon depends on how late the threads run
    // (a CTest neighbour on the same two cores): wait for them rather than a fixed time.
    std::this_thread::sleep_for(800ms);
    for (int i = 0; i < 100 && rt.metrics().overlaysShown.load() <= 5u; ++i)
        std::this_thread::sleep_for(50ms);
    rt.stop();

    EXPECT_GT(rt.metrics().overlaysShown.load(), 5u) << "the overlay still gets refreshes";
    EXPECT_EQ(rt.metrics().scansAcquired.load(), 1u) << "scan frames found their patterns";

    // No frame the pipeline analysed was exposed while the overlay was on screen. The exposure
    // prediction keeps nearly every exposure dark; a frame it misses (a late thread on a busy
    // machine) is caught by the worker against the record of lit refreshes and dropped.
    const auto flips = display->flips();
    const auto windows = left->windows();
    const auto processed = fixed->processed();
    int overlays = 0, predictionMisses = 0;
    for (size_t i = 0; i + 1 < flips.size(); ++i) {
        if (!flips[i].overlay)
            continue;
        ++overlays;
        const int64_t a = flips[i].vblankNs, z = flips[i + 1].vblankNs;
        for (const auto& [s, e] : windows) {
            if (!(s < z && e > a))
                continue;
            ++predictionMisses;
            EXPECT_EQ(std::count(processed.begin(), processed.end(), s), 0)
                << "the pipeline analysed a frame lit by the overlay [" << a << ", " << z << ")";
        }
    }
    EXPECT_GT(overlays, 0);
    // How often the prediction misses depends on how late the threads run (a CTest neighbour
    // on the same two cores); the safety property above does not. On an idle machine it is
    // 0-1 per run.
    EXPECT_LE(predictionMisses, 2 + overlays / 4) << "the prediction should rarely miss";
}

} // namespace
} // namespace vl::test
