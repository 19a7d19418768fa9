// live_sim_rig.h - the SimRig the daemon's simulated cameras render from.
//
// Construction draws the hand scene of the seed (the same scene as `veinlight simulate --kind
// hand --seed N`) and precomputes, per camera, the light maps of the hand at rest (and the
// projector's shadow map); render() then only combines them (frame_composer.h). When the motion
// script has the hand displaced, the light is warped by a homography: the one that best maps
// where ~500 skin points seen by that camera are now to where they were (through the camera's
// distortion). That is an approximation (a hand is not a plane); a flat projector frame (a
// scan's white checks, which must see the hand move) moves with it, structured frames keep the
// rest mapping (frame_composer.h). Offline sequences (capture_renderer.h) re-render each pose
// exactly.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "hal/sim/frame_composer.h"
#include "hal/sim/motion_script.h"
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
    // Hand frame -> world at time t (the rest pose composed with the motion script).
    [[nodiscard]] geometry::RigidTransform handPose(double tSeconds) const;
    // The homography render() uses for view `view` at time t (frame pixel -> rest pixel).
    [[nodiscard]] cv::Matx33d motionWarp(io::View view, double tSeconds) const;

private:
    struct Key {
        explicit Key() = default;
    };

public:
    explicit LiveSimRig(Key) {} // only make() can build one

private:
    struct PerView {
        ViewMaps maps;
        std::unique_ptr<FrameComposer> composer;
        // Skin points this camera sees at rest (world frame) and their pixels: the motion
        // homography is fitted to where they move.
        std::vector<cv::Vec3d> anchors;
        std::vector<cv::Point2d> anchorPixels;
        geometry::CameraModel model;
        geometry::RigidTransform worldToCamera;
    };

    Scene scene_;
    MotionScript motion_;
    std::array<PerView, 2> views_;
};

} // namespace vl::sim
