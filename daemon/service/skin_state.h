// skin_state.h - the newest skin scan, as the worker's pipeline uses it.
//
// Made by the scan processor once per completed scan, immutable after, and shared through
// an atomic shared_ptr (the worker takes the newest with one atomic load per frame; the
// processor publishes a new one). The worker judges, frame by frame, whether the hand is still
// where it was scanned; only then is the skin used.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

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

class SkinStore {
public:
    void publish(std::shared_ptr<const SkinState> state) {
        current_.store(std::move(state), std::memory_order_release);
    }
    [[nodiscard]] std::shared_ptr<const SkinState> load() const {
        return current_.load(std::memory_order_acquire);
    }

private:
    std::atomic<std::shared_ptr<const SkinState>> current_;
};

} // namespace vl::service
