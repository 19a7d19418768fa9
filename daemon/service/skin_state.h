// skin_state.h - the newest skin scan, as the worker's pipeline uses it.
//
// Made by the scan processor once per completed scan, immutable after, and shared through
// SkinStore (the worker takes the newest once per frame; the processor publishes a new one).
// The worker judges, frame by frame, whether the hand is still where it was scanned; only then
// is the skin used.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>

#include "pipeline/render/plane_warp.h"
#include "pipeline/structured_light/skin_model.h"

namespace vl::service {

struct SkinState {
    uint32_t scanId = 0;
    std::shared_ptr<const structured_light::SkinModel> model;
    // The projector warp through the scanned skin (null if it could not be built), and the
    // plane warp at the skin's median depth, for when the hand has moved since the scan.
    std::shared_ptr<const render::PlaneWarp> surfaceWarp;
    std::shared_ptr<const render::PlaneWarp> planeWarp;
    double medianDepthMm = 0.0;
    // Each view's shading by the scanned relief (left, right; empty where it could not be
    // computed or segmentation.skin_shading is off), divided out of the NIR frames of the 3D
    // path while the hand stays where it was scanned.
    std::array<cv::Mat1f, 2> shading;
};

// One writer (the scan processor, once per scan), one reader (the worker, once per frame).
// A mutex held for a pointer copy, not std::atomic<std::shared_ptr>: GCC 12's is itself a
// lock (a spin on the pointer's low bit) that ThreadSanitizer cannot see, so every publish
// beside a load was reported as a race (google/sanitizers#1558); this one costs the same and
// TSan checks it. The old state is released outside the lock.
class SkinStore {
public:
    void publish(std::shared_ptr<const SkinState> state) {
        {
            const std::lock_guard lock(mutex_);
            current_.swap(state);
        }
        // `state` now holds the previous skin, freed here if the worker no longer uses it.
    }
    [[nodiscard]] std::shared_ptr<const SkinState> load() const {
        const std::lock_guard lock(mutex_);
        return current_;
    }

private:
    mutable std::mutex mutex_;
    std::shared_ptr<const SkinState> current_;
};

} // namespace vl::service
