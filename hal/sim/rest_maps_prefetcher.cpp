// rest_maps_prefetcher.cpp
#include "hal/sim/rest_maps_prefetcher.h"

#include <chrono>
#include <exception>
#include <sys/resource.h>
#include <unistd.h>
#include <utility>

namespace vl::sim {

RestMapsPrefetcher::RestMapsPrefetcher(const Scene& scene, const RigRays& rays,
                                       const MotionScript& motion,
                                       std::shared_ptr<const RestMaps> initial)
    : scene_(scene)
    , rays_(rays)
    , motion_(motion)
    , current_(std::move(initial))
    , thread_([this](const std::stop_token& stop) { run(stop); }) {}

std::shared_ptr<const RestMaps> RestMapsPrefetcher::mapsFor(double t) {
    const std::lock_guard lock(mutex_);
    latestCycle_ = std::max(latestCycle_, motion_.demoCycle(t));
    const long rest = motion_.restAt(t);
    if (rest > decidedRest_) {
        // The first render of this rest's still phase: the one moment its maps may be adopted.
        // run() computes a set only once retired_ is freed, and each published set retires at
        // most one, so retired_ is empty here (unless time ran backwards over a whole rest;
        // the set it held is then freed by this render, which is harmless, only slower).
        decidedRest_ = rest;
        if (pending_ && pending_->rest == rest) {
            retired_ = std::move(current_);
            current_ = std::move(pending_);
        } else if (pending_ && pending_->rest < rest) {
            retired_ = std::move(pending_); // too late for its rest
        }
    }
    return current_;
}

void RestMapsPrefetcher::run(const std::stop_token& stop) {
    // Nice is per thread on Linux: the daemon's frame threads come first. 10, as the scan
    // recording: at 19 the demo daemon starved it (a rest's maps, 4.4 s of one core, took
    // 10-20 s and came too late for every rest), at 10 they are ready for the next rest and
    // the frame rate is the same.
    ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 10);
    RestMapsRequest request;
    request.parallel = false;
    request.stop = stop;
    while (!stop.stop_requested()) {
        std::shared_ptr<const RestMaps> unused; // freed outside the lock
        long next = 0;
        bool due = false;
        {
            const std::lock_guard lock(mutex_);
            // use_count() is exact here: once retired, nobody can take a new reference.
            if (retired_ && retired_.use_count() == 1)
                unused = std::move(retired_);
            next = latestCycle_ + 1;
            // The next rest's maps, unless they are there already or a retired set still
            // waits to be freed (see mapsFor()).
            due = !retired_ && !(pending_ && pending_->rest >= next) && current_->rest < next;
        }
        unused.reset();
        if (!due) {
            std::unique_lock lock(mutex_);
            wake_.wait_for(lock, stop, std::chrono::milliseconds(50), [] { return false; });
            continue;
        }
        std::shared_ptr<const RestMaps> maps;
        try {
            maps = computeRestMaps(scene_, rays_, next, motion_.restOffset(next), request);
        } catch (const std::exception&) {
            // Out of memory: the rig keeps warping from the maps it has.
            return;
        }
        if (!maps)
            return; // stopped
        const std::lock_guard lock(mutex_);
        if (next > decidedRest_) {
            unused = std::exchange(pending_, std::move(maps)); // a rest the renders skipped
            prepared_.store(next, std::memory_order_release);
        } else {
            unused = std::move(maps); // its still phase began without it
        }
    }
}

} // namespace vl::sim
