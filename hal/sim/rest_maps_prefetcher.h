// rest_maps_prefetcher.h - keeps the live SimRig's light maps at the demo script's rests.
//
// The live rig renders a displaced hand by warping the light of the pose it has maps for (a
// homography, exact only for a plane) and keeps the stripes of a scan in that pose. Without
// new maps, a hand that moved to a new rest would be rendered approximately for ever, and a
// scan there would decode the old pose. So while the hand rests at rest c and moves on, a
// background thread (nice 10, one core, no OpenCV pool) computes the maps of rest c + 1; the
// first render in rest c + 1's still phase adopts them if they are ready. They are adopted
// only then, never later in a still phase: the scheduler scans a hand that is still, so no
// scan sees its stripes change mapping half-way; maps that come too late are dropped (that
// rest stays warped). Renders hold the maps they use by shared_ptr; replaced maps are freed
// by the background thread once no render holds them, never in a render.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "hal/sim/motion_script.h"
#include "hal/sim/rest_maps.h"

namespace vl::sim {

class RestMapsPrefetcher {
public:
    // `scene`, `rays` and `motion` must outlive this; `initial` is rest 0's maps.
    RestMapsPrefetcher(const Scene& scene, const RigRays& rays, const MotionScript& motion,
                       std::shared_ptr<const RestMaps> initial);
    // Stops the background thread (a computation in progress stops within a row) and joins it.
    ~RestMapsPrefetcher() = default;
    RestMapsPrefetcher(const RestMapsPrefetcher&) = delete;
    RestMapsPrefetcher& operator=(const RestMapsPrefetcher&) = delete;

    // The maps to render time t from. Safe from several threads; t should not go backwards by
    // more than a frame (the adoption decision is taken once per rest). Does not allocate.
    [[nodiscard]] std::shared_ptr<const RestMaps> mapsFor(double tSeconds);

    // The newest rest whose maps are ready (adopted or waiting for their still phase).
    [[nodiscard]] long preparedRest() const { return prepared_.load(std::memory_order_acquire); }

private:
    void run(const std::stop_token& stop);

    const Scene& scene_;
    const RigRays& rays_;
    const MotionScript& motion_;

    std::mutex mutex_;
    std::condition_variable_any wake_;        // never notified: run()'s 50 ms poll, ended by a stop
    std::shared_ptr<const RestMaps> current_; // what renders use
    std::shared_ptr<const RestMaps> pending_; // the next rest's maps, before its still phase
    std::shared_ptr<const RestMaps> retired_; // replaced; freed by run() once nobody holds it
    long latestCycle_ = 0;                    // MotionScript::demoCycle of the latest render
    long decidedRest_ = 0; // the newest rest whose still phase has begun (maps adopted or not)
    std::atomic<long> prepared_{0};

    std::jthread thread_; // last: it starts once everything above is built
};

} // namespace vl::sim
