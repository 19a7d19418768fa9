// The live SimRig's rest maps under threads (this binary also runs under TSan and ASan): both
// views render in their own threads while the background thread computes each next rest's
// maps and the renders adopt them and retire the old ones.
#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

#include "hal/sim/live_sim_rig.h"

namespace vl::test {
namespace {

using Clock = std::chrono::steady_clock;

TEST(SimRigRestThreads, BothViewsRenderThroughRestChangesWhileMapsAreReplaced) {
    sim::SimRigOptions o;
    o.seed = 2;
    o.motion = "demo";
    o.stillS = 1.0;
    o.movingS = 0.5;
    o.cameraSize = {160, 128};
    o.projectorSize = {160, 90};
    // The rig's one-off precompute runs on OpenCV's pool, whose TBB synchronisation TSan cannot
    // see (it reports the pool's reads of the loop body as races): here it runs serially. The
    // background thread never uses the pool.
    const int poolThreads = cv::getNumThreads();
    cv::setNumThreads(1);
    auto made = sim::LiveSimRig::make(o);
    cv::setNumThreads(poolThreads);
    ASSERT_TRUE(made.ok()) << made.error().message;
    sim::LiveSimRig& rig = **made;

    // The script's time is driven here, not by the clock: it enters each next rest only once
    // that rest's maps are ready (a busy or sanitized machine may take long for them; what is
    // tested is the hand-over, not the speed). The right view renders all along at that time.
    std::atomic<double> scriptTime{0.1};
    std::atomic<bool> done{false};
    std::atomic<long> rightFrames{0};
    std::thread right([&] {
        cv::Mat frame(rig.cameraSize(), CV_8UC1);
        while (!done.load()) {
            rig.render(io::View::Right, scriptTime.load(), 0.004, 2.0, sim::Illumination{}, frame);
            rightFrames.fetch_add(1);
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
    });
    cv::Mat frame(rig.cameraSize(), CV_8UC1);
    const auto renderLeftFor = [&](double t, std::chrono::milliseconds wall) {
        scriptTime = t;
        const auto until = Clock::now() + wall;
        do {
            rig.render(io::View::Left, t, 0.004, 2.0, sim::Illumination{}, frame);
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        } while (Clock::now() < until);
    };
    const double period = o.stillS + o.movingS;
    const auto deadline = Clock::now() + std::chrono::minutes(3);
    long adopted = 0;
    for (long rest = 1; rest <= 3; ++rest) {
        const double restStart = static_cast<double>(rest) * period;
        // Mid-move towards this rest until its maps are ready, then into its still phase.
        while (rig.preparedRest() < rest && Clock::now() < deadline)
            renderLeftFor(restStart - 0.25, std::chrono::milliseconds(20));
        if (rig.preparedRest() < rest)
            break;
        renderLeftFor(restStart + 0.1, std::chrono::milliseconds(50));
        const long used = rig.mapsRest(restStart + 0.1);
        EXPECT_EQ(used, rest);
        adopted = std::max(adopted, used);
    }
    done = true;
    right.join();
    EXPECT_EQ(adopted, 3) << "rest maps prepared up to " << rig.preparedRest();
    EXPECT_GT(rightFrames.load(), 10);
}

} // namespace
} // namespace vl::test
