// live_sim_rig.h - the SimRig the daemon's simulated cameras render from.
//
// Construction draws the hand scene of the seed (the same scene as `veinlight simulate --kind
// hand --seed N`) and precomputes, per camera, the light maps of the hand at rest (and the
// projector's shadow map); render() then only combines them (frame_composer.h). When the motion
// script has the hand displaced from the pose of its maps, the light is warped by a homography:
// the one that best maps where ~500 skin points seen by that camera are now to where they were
// (through the camera's distortion). That is an approximation (a hand is not a plane); a flat
// projector frame (a scan's white checks, which must see the hand move) moves with it,
// structured frames keep the mapping of the maps' pose (frame_composer.h). With the demo
// script, the maps of each next rest are computed in the background (rest_maps_prefetcher.h),
// so a resting hand is rendered exactly and a scan of it decodes the pose it is in; the warp
// covers the moves. Offline sequences (capture_renderer.h) re-render each pose exactly.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "hal/sim/frame_composer.h"
#include "hal/sim/motion_script.h"
#include "hal/sim/rest_maps.h"
#include "hal/sim/rest_maps_prefetcher.h"
#include "hal/sim/scene.h"
#include "hal/sim/sim_rig.h"
#include "hal/sim/view_maps.h"

namespace vl::sim {

class LiveSimRig final : public SimRig {
public:
    static Expected<std::unique_ptr<LiveSimRig>> make(const SimRigOptions& options);

    [[nodiscard]] const geometry::Rig& calibration() const override { return scene_.rig(); }
    [[nodiscard]] cv::Size cameraSize() const override { return scene_.options.cameraSize; }
    void render(io::View view, double tSeconds, double exposureS, double gain,
                const Illumination& light, cv::Mat& out) override;
    [[nodiscard]] bool isMoving(double tSeconds) const override {
        return motion_.isMoving(tSeconds);
    }

    [[nodiscard]] const Scene& scene() const { return scene_; }
    [[nodiscard]] const MotionScript& motion() const { return motion_; }
    // Hand frame -> world at time t (the rest pose composed with the motion script).
    [[nodiscard]] geometry::RigidTransform handPose(double tSeconds) const;
    // The homography render() uses for view `view` at time t (frame pixel -> pixel of the pose
    // it renders from); the identity when the maps are of the pose at t.
    [[nodiscard]] cv::Matx33d motionWarp(io::View view, double tSeconds);
    // The motion script's rest whose maps render() uses at time t (0 = the scene's own pose).
    [[nodiscard]] long mapsRest(double tSeconds);
    // Whether the rests are re-rendered in the background (the demo script, restRenders on).
    [[nodiscard]] bool rendersRests() const { return prefetcher_ != nullptr; }
    // The newest rest whose maps are ready (0 without the background re-render).
    [[nodiscard]] long preparedRest() const {
        return prefetcher_ ? prefetcher_->preparedRest() : 0;
    }
    // The noise seed of one exposure: the same exposure renders the same noise.
    [[nodiscard]] static uint64_t exposureNoiseSeed(uint64_t sceneSeed, io::View view,
                                                    double tSeconds, double exposureS, double gain);

private:
    struct Key {
        explicit Key() = default;
    };

public:
    explicit LiveSimRig(Key) {} // only make() can build one

private:
    struct PerView {
        std::unique_ptr<FrameComposer> composer;
        geometry::CameraModel model;
        geometry::RigidTransform worldToCamera;
    };
    [[nodiscard]] std::shared_ptr<const RestMaps> mapsFor(double tSeconds);
    [[nodiscard]] cv::Matx33d warpFrom(const RestMaps& maps, io::View view, double tSeconds) const;

    Scene scene_;
    MotionScript motion_;
    RigRays rays_;
    std::array<PerView, 2> views_;
    std::shared_ptr<const RestMaps> restMaps_;       // rest 0's maps, when there is no prefetcher
    std::unique_ptr<RestMapsPrefetcher> prefetcher_; // last: stopped before the rest goes
};

} // namespace vl::sim
