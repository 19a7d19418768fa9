// The live SimRig with the demo script: a hand resting at a new place is rendered from maps of
// that pose (computed in the background), exactly as if the scene had been drawn there; a move
// is warped from the last rest's maps; destroying the rig stops the background work at once.
#include <chrono>

#include <gtest/gtest.h>

#include "hal/sim/frame_composer.h"
#include "hal/sim/live_sim_rig.h"
#include "hal/sim/rest_maps.h"
#include "tests/support/test_support.h"

namespace vl::sim {
namespace {

using Clock = std::chrono::steady_clock;

SimRigOptions demoRig(cv::Size camera = {320, 256}) {
    SimRigOptions o;
    o.seed = 3;
    o.motion = "demo"; // still 3 s, move 1.5 s: rest 1 from 4.5 s to 7.5 s
    o.cameraSize = camera;
    o.projectorSize = {640, 360};
    return o;
}

std::unique_ptr<LiveSimRig> makeLive(const SimRigOptions& o) {
    auto r = LiveSimRig::make(o);
    EXPECT_TRUE(r.ok()) << r.error().message;
    return r.ok() ? std::move(*r) : nullptr;
}

// Waits (up to a minute: the machine may be busy) for the maps of `rest` to be ready.
bool waitForRest(const LiveSimRig& rig, long rest) {
    return vl::test::eventually([&] { return rig.preparedRest() >= rest; },
                                std::chrono::seconds(60), std::chrono::milliseconds(20));
}

TEST(LiveRigRests, AHandRestingAtANewPlaceIsRenderedFromMapsOfThatPose) {
    auto rig = makeLive(demoRig());
    ASSERT_NE(rig, nullptr);
    const double exposure = 0.008, gain = 2.0;
    cv::Mat live(rig->cameraSize(), CV_8UC1);
    rig->render(io::View::Left, 0.5, exposure, gain, Illumination{}, live);
    EXPECT_EQ(rig->mapsRest(0.5), 0);
    ASSERT_TRUE(waitForRest(*rig, 1)) << "the background thread never delivered rest 1's maps";

    const double t = 5.0; // the first render of rest 1's still phase adopts its maps
    rig->render(io::View::Left, t, exposure, gain, Illumination{}, live);
    EXPECT_EQ(rig->mapsRest(t + 0.5 * exposure), 1);
    const cv::Matx33d H = rig->motionWarp(io::View::Left, t + 0.5 * exposure);
    EXPECT_LT(cv::norm(H - cv::Matx33d::eye()), 1e-9) << "a resting hand needs no warp";

    // The same frame composed from maps computed for that pose here: bit for bit.
    const Scene& scene = rig->scene();
    const auto maps = computeRestMaps(scene, makeRigRays(scene), 1, rig->motion().restOffset(1));
    ASSERT_NE(maps, nullptr);
    FrameComposer composer(scene.options.cameraSize, scene.options.projectorSize);
    ExposureRequest req;
    req.exposureS = exposure;
    req.gain = gain;
    req.noiseSeed = LiveSimRig::exposureNoiseSeed(scene.seed, io::View::Left, t, exposure, gain);
    cv::Mat exact(rig->cameraSize(), CV_8UC1);
    composer.compose(maps->views[0].maps, scene.sensors[0], scene.projector, Illumination{}, req,
                     exact);
    EXPECT_EQ(cv::countNonZero(live != exact), 0);

    // And the pose is where the hand is: rest 1 is a real displacement of a few millimetres.
    EXPECT_GT(cv::norm(rig->motion().restOffset(1).t), 1.0);
    EXPECT_LT(cv::norm(rig->motion().offset(t).t - rig->motion().restOffset(1).t), 1e-12);
}

TEST(LiveRigRests, AMoveIsWarpedFromTheLastRestsMaps) {
    auto rig = makeLive(demoRig());
    ASSERT_NE(rig, nullptr);
    ASSERT_TRUE(waitForRest(*rig, 1));
    EXPECT_EQ(rig->mapsRest(5.0), 1);
    const double moving = 8.0; // from rest 1 to rest 2
    ASSERT_TRUE(rig->isMoving(moving));
    EXPECT_EQ(rig->mapsRest(moving), 1);
    EXPECT_GT(cv::norm(rig->motionWarp(io::View::Left, moving) - cv::Matx33d::eye()), 1e-6);
}

TEST(LiveRigRests, MapsNotReadyWhenTheirStillPhaseBeginsAreNotAdoptedInIt) {
    // Rest 2's maps are computed only once a render reached rest 1 (the worker looks one rest
    // ahead); rendering rest 2's start right after that finds them not ready, and the whole of
    // rest 2 stays on rest 1's maps: a scan in it never sees its stripes change mid-way.
    auto rig = makeLive(demoRig({640, 512}));
    ASSERT_NE(rig, nullptr);
    ASSERT_TRUE(waitForRest(*rig, 1));
    EXPECT_EQ(rig->mapsRest(5.0), 1);
    EXPECT_EQ(rig->mapsRest(9.5), 1) << "rest 2 (9 s - 12 s) began before its maps were ready";
    // The worker drops rest 2's late maps and goes on to rest 3, which it has in time.
    ASSERT_TRUE(waitForRest(*rig, 3));
    EXPECT_EQ(rig->mapsRest(11.0), 1);
    EXPECT_EQ(rig->mapsRest(14.0), 3);
}

TEST(LiveRigRests, DestroyingTheRigStopsTheBackgroundWorkPromptly) {
    auto rig = makeLive(demoRig({1280, 1024})); // its background maps take seconds
    ASSERT_NE(rig, nullptr);
    const auto start = Clock::now();
    rig.reset();
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    EXPECT_LT(ms, 500.0) << "the daemon has 2 s for SIGTERM";
}

TEST(LiveRigRests, OnlyTheDemoScriptWithRestRendersOnHasTheBackgroundThread) {
    EXPECT_TRUE(makeLive(demoRig())->rendersRests());
    SimRigOptions o = demoRig();
    o.restRenders = false;
    auto rig = makeLive(o);
    ASSERT_NE(rig, nullptr);
    EXPECT_FALSE(rig->rendersRests());
    EXPECT_EQ(rig->preparedRest(), 0);
    EXPECT_EQ(rig->mapsRest(5.0), 0) << "without rest renders rest 1 is warped from the start";
    for (const char* script : {"still", "tremor", "moving"}) {
        SimRigOptions other = demoRig();
        other.motion = script;
        EXPECT_FALSE(makeLive(other)->rendersRests()) << script << " has no rests";
    }
}

} // namespace
} // namespace vl::sim
