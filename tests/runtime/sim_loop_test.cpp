// The closed loop of the simulated rig: the real output thread, capture threads and worker on
// simulated cameras whose light comes from the LED timeline and the projector tap. With the
// exposure inside the dark refresh no NIR frame sees projector light; with an exposure longer
// than a refresh, frames are polluted - so the check can fail.
#include <thread>

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include "daemon/service/runtime.h"
#include "hal/file/null_display.h"
#include "hal/sim/light_timeline.h"
#include "hal/sim/projector_tap.h"
#include "hal/sim/sim_camera.h"
#include "hal/sim/sim_gpio.h"
#include "tests/runtime/fake_devices.h"

namespace vl::test {
namespace {

using namespace std::chrono_literals;

// A scene that renders a textured hand plus whatever light reaches it, so that the runtime
// sees a hand (and the counts come from the real SimCamera/LightTimeline path).
class FlatSimRig final : public sim::SimRig {
public:
    explicit FlatSimRig(cv::Size size)
        : size_(size) {}
    [[nodiscard]] const geometry::Rig& calibration() const override { return rig_; }
    [[nodiscard]] cv::Size cameraSize() const override { return size_; }
    void render(io::View, double, double, double, const sim::Illumination& light,
                cv::Mat& out) override {
        for (int y = 0; y < out.rows; ++y) {
            auto* row = out.ptr<uint8_t>(y);
            for (int x = 0; x < out.cols; ++x)
                row[x] = static_cast<uint8_t>((120 + 40 * ((x / 7 + y / 9) % 2)) *
                                              std::max(0.2, light.nirLedFraction));
        }
    }
    [[nodiscard]] bool isMoving(double) const override { return false; }

private:
    cv::Size size_;
    geometry::Rig rig_;
};

struct SimLoop {
    sim::SimCamera* left = nullptr;
    std::unique_ptr<service::Runtime> runtime;
};

SimLoop makeLoop(int exposureUs) {
    hal::Clock& clock = hal::MonotonicClock::instance();
    const cv::Size cam(320, 256), proj(160, 90);
    config::Config c;
    c.camera.nirExposureUs = exposureUs;
    c.schedule.scanOnStart = false;
    c.schedule.rescanS = 3600;
    c.gpio.ledSettleUs = 500;
    auto rig = std::make_shared<FlatSimRig>(cam);
    auto light = std::make_shared<sim::LightTimeline>(proj);
    service::Backends b;
    const int64_t epoch = clock.nowNs();
    auto l = std::make_unique<sim::SimCamera>(rig, io::View::Left, light, clock, epoch);
    SimLoop loop;
    loop.left = l.get();
    b.left = std::move(l);
    b.right = std::make_unique<sim::SimCamera>(rig, io::View::Right, light, clock, epoch);
    b.display = std::make_unique<sim::ProjectorTap>(
        std::make_unique<hal::NullDisplay>(clock, proj, 60.0), light);
    b.gpio = std::make_unique<sim::SimGpio>(
        std::vector<hal::GpioLineSpec>{{"nir_leds", "0", false}}, clock, light);
    b.ledLine = 0;
    b.calibrated = true;
    b.scanLayout = structured_light::GrayCodeLayout(proj, 4);
    b.simRig = rig;
    b.light = light;
    loop.runtime = std::make_unique<service::Runtime>(
        std::move(b), std::make_unique<FixedOverlayPipeline>(), c, clock);
    return loop;
}

TEST(SimLoop, NirExposuresInsideTheDarkRefreshSeeNoProjectorLight) {
    spdlog::set_level(spdlog::level::warn);
    SimLoop loop = makeLoop(8000); // 8 ms < 16.7 ms refresh
    loop.runtime->start();
    std::this_thread::sleep_for(1500ms);
    loop.runtime->stop();
    ASSERT_GT(loop.runtime->metrics().overlaysShown.load(), 10u) << "the overlay was projected";
    ASSERT_GT(loop.left->nirFrames(), 15u);
    EXPECT_EQ(loop.left->nirFramesLitByProjector(), 0u);
}

TEST(SimLoop, AnExposureLongerThanARefreshIsPollutedByTheOverlay) {
    spdlog::set_level(spdlog::level::warn);
    SimLoop loop = makeLoop(25000); // 25 ms spills into the overlay refresh
    loop.runtime->start();
    std::this_thread::sleep_for(1500ms);
    loop.runtime->stop();
    ASSERT_GT(loop.left->nirFrames(), 10u);
    EXPECT_GT(loop.left->nirFramesLitByProjector(), 0u);
}

} // namespace
} // namespace vl::test
