// ground_truth.h - the ground truth of a simulated capture (DIR/gt/, docs/simulator.md), loaded
// back for tests: true 3D veins, per-view masks and 2D centrelines, the skin surface as queries,
// the projector's vein footprint, and for calibration captures the board poses and true corners.
//
//   auto gt = vl::sim::GroundTruth::load(dir);            // dir = the capture directory
//   const auto& veins = gt->veins();                      // frame 0, world = left camera frame
//   auto hit = gt->skinAlongPixel(vl::io::View::Left, {640.2, 511.7});
//   auto near = gt->closestSkinPoint(p);                  // point, normal, signed distance
//
// The surface queries regenerate the scene from gt/scene.json (the simulator is deterministic)
// and check it against gt/calib.yaml and gt/veins.json, so a capture from another simulator
// version is refused instead of answered wrongly.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "hal/io/capture_dir.h"
#include "hal/sim/capture_renderer.h"
#include "hal/sim/scene_ablation.h"
#include "hal/sim/truth_files.h"
#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"

namespace vl::sim {

struct Scene;

struct SkinPoint {
    cv::Vec3d point;     // world (left camera) frame, mm
    cv::Vec3d normal;    // unit, out of the skin (towards the cameras)
    double distance = 0; // along the query ray, or from the query point (see each query)
    bool onHand = true;  // false where the ray met the table / wall instead
};

// Per view, per frame: the masks of gt/ (CV_8U, 0/255) and the 2D centrelines.
struct ViewTruth {
    cv::Mat handMask;
    cv::Mat veinMask;            // veins whose contrast is at least visibilityFloor()
    cv::Mat veinTubeMask;        // every vein, however faint
    cv::Mat centreline;          // 1-px centrelines of the visible veins
    cv::Mat projectorLit;        // pixels the projector lights (frame 0 only; empty otherwise)
    ViewCentrelines centrelines; // sub-pixel, index-aligned with veins(frame)
};

struct TrueBoardPose {
    std::string folder; // pose_NN
    geometry::RigidTransform boardToWorld;
    std::vector<cv::Point2d> left, right, projector; // true inner-corner pixels, row by row
};

class GroundTruth {
public:
    // `capture` is the capture directory (holding gt/).
    static Expected<GroundTruth> load(const std::filesystem::path& capture);

    [[nodiscard]] CaptureKind kind() const { return kind_; }
    [[nodiscard]] uint64_t seed() const { return seed_; }
    // The parts of the hand its capture was rendered without (scene_ablation.h; none for a
    // capture of the scene as it is).
    [[nodiscard]] const SceneAblation& without() const { return without_; }
    [[nodiscard]] const geometry::Rig& rig() const { return rig_; }
    // Masks hold a vein only where its peak NIR contrast is at least this (0.02 = 2 %).
    [[nodiscard]] double visibilityFloor() const { return floor_; }

    // Frames (NIR frames of the capture; frame 0 is also the pose of the Gray-code scan).
    [[nodiscard]] int frameCount() const { return static_cast<int>(poses_.size()); }
    [[nodiscard]] double frameTime(int frame) const {
        return times_.at(static_cast<size_t>(frame));
    }
    // Object (hand / plane) frame -> world at a frame.
    [[nodiscard]] const geometry::RigidTransform& objectPose(int frame = 0) const {
        return poses_.at(static_cast<size_t>(frame));
    }

    // True veins at a frame's pose (world frame), as in gt/veins.json.
    [[nodiscard]] std::vector<TrueVein> veins(int frame = 0) const;
    // Masks and centrelines of one view at a frame (loaded from gt/ or gt/frames/NNNN/).
    [[nodiscard]] Expected<ViewTruth> view(io::View view, int frame = 0) const;
    // Vein footprint in projector pixels at frame 0 (visible veins, CV_8U 0/255).
    [[nodiscard]] const cv::Mat& projectorVeinMask() const { return projectorVeins_; }
    // ... at a frame of a sequence (gt/frames/NNNN/projector_vein_mask.png; frame 0 as above).
    [[nodiscard]] Expected<cv::Mat> projectorVeinMask(int frame) const;

    // First surface along a ray (world frame; dir need not be unit). onHand says whether it is
    // the skin (or the plane target) rather than the table. distance = along the unit ray.
    [[nodiscard]] std::optional<SkinPoint> castRay(const cv::Vec3d& origin, const cv::Vec3d& dir,
                                                   int frame = 0) const;
    // What a camera pixel sees (through the camera's distortion).
    [[nodiscard]] std::optional<SkinPoint> skinAlongPixel(io::View view, cv::Point2d pixel,
                                                          int frame = 0) const;
    // The skin (or plane) point nearest to p, with its normal; distance is signed: positive
    // below the skin (inside the hand), negative above it.
    [[nodiscard]] std::optional<SkinPoint> closestSkinPoint(const cv::Vec3d& p,
                                                            int frame = 0) const;
    // The projector pixel that lights what this camera pixel sees, if the projector reaches it
    // (inside its image, not in a shadow).
    [[nodiscard]] std::optional<cv::Point2d> projectorPixel(io::View view, cv::Point2d pixel,
                                                            int frame = 0) const;

    // Calibration captures: the board and where it was for each pose folder.
    [[nodiscard]] const std::vector<TrueBoardPose>& boardPoses() const { return boardPoses_; }

private:
    std::filesystem::path root_;
    CaptureKind kind_ = CaptureKind::Hand;
    uint64_t seed_ = 0;
    SceneAblation without_;
    geometry::Rig rig_;
    double floor_ = 0.02;
    std::vector<geometry::RigidTransform> poses_;
    std::vector<double> times_;
    std::shared_ptr<const Scene> scene_;
    cv::Mat projectorVeins_;
    std::vector<TrueBoardPose> boardPoses_;
};

} // namespace vl::sim
