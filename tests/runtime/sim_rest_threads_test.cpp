// The live SimRig's rest maps under threads (this binary also runs under TSan and ASan): both
// views render in their own threads, paced like the daemon's cameras, while the background
// thread computes each next rest's maps and the renders adopt them and retire the old ones.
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
    o.stillS = 2.0; // each next rest has 2.5 s to be computed (emulated aarch64 too)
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

    // Script time follows the clock (as in the daemon) until the left view has rendered from
    // two rests' background maps, or for a minute on a slow (sanitized, emulated, busy) machine.
    const auto start = Clock::now();
    const auto scriptTime = [&] {
        return std::chrono::duration<double>(Clock::now() - start).count();
    };
    std::atomic<bool> done{false};
    std::atomic<long> rightFrames{0};
    std::thread right([&] {
        cv::Mat frame(rig.cameraSize(), CV_8UC1);
        while (!done.load()) {
            rig.render(io::View::Right, scriptTime(), 0.004, 2.0, sim::Illumination{}, frame);
            rightFrames.fetch_add(1);
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
    });
    cv::Mat frame(rig.cameraSize(), CV_8UC1);
    long adopted = 0;
    while (adopted < 2 && scriptTime() < 60.0) {
        const double t = scriptTime();
        rig.render(io::View::Left, t, 0.004, 2.0, sim::Illumination{}, frame);
        adopted = std::max(adopted, rig.mapsRest(t + 0.002));
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    done = true;
    right.join();
    EXPECT_GE(adopted, 2) << "rest maps prepared up to " << rig.preparedRest();
    EXPECT_GT(rightFrames.load(), 10);
}

} // namespace
} // namespace vl::test
