// board_poses.cpp
#include "hal/sim/board_poses.h"

#include <cmath>
#include <numbers>

namespace vl::sim {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

bool projectAll(const std::vector<cv::Vec3d>& world, const geometry::CameraModel& model,
                const geometry::RigidTransform& worldToView, double margin,
                std::vector<cv::Point2d>& out) {
    out.clear();
    for (const cv::Vec3d& p : world) {
        const cv::Vec3d q = worldToView.apply(p);
        if (q[2] <= 1)
            return false;
        const cv::Point2d px = model.project(q);
        if (!model.contains(px, margin))
            return false;
        out.push_back(px);
    }
    return true;
}
} // namespace

std::vector<cv::Vec3d> boardCorners(const ChessBoard& b) {
    std::vector<cv::Vec3d> c;
    for (int r = 0; r < b.rows; ++r)
        for (int k = 0; k < b.cols; ++k)
            c.emplace_back(k * b.squareMm, r * b.squareMm, 0.0);
    return c;
}

std::vector<BoardPose> generateBoardPoses(const Scene& scene, int count, SimRandom& rng) {
    std::vector<BoardPose> poses;
    const cv::Vec3d forward = scene.forward();
    const cv::Vec3d right = scene.layout.centreToWorld.R * cv::Vec3d(1, 0, 0);
    const cv::Vec3d down = scene.layout.centreToWorld.R * cv::Vec3d(0, 1, 0);
    const cv::Vec3d centre = scene.layout.centreToWorld.t;
    const std::vector<cv::Vec3d> corners = boardCorners(scene.board);
    const cv::Vec3d mid((scene.board.cols - 1) * scene.board.squareMm / 2,
                        (scene.board.rows - 1) * scene.board.squareMm / 2, 0);
    const double scale = scene.options.cameraSize.width / 1280.0;
    for (int tries = 0; static_cast<int>(poses.size()) < count && tries < 20000; ++tries) {
        const bool frontal = poses.empty();
        const double distance = rng.uniform(300, 420);
        const double ox = rng.uniform(-25, 25);
        const double oy = rng.uniform(-20, 20);
        const double axisAngle = rng.uniform(0, 2 * std::numbers::pi);
        const double tilt = frontal ? rng.uniform(0, 5) * kDeg : rng.uniform(10, 40) * kDeg;
        const double spin = rng.uniform(-25, 25) * kDeg;
        const cv::Vec3d axis = std::cos(axisAngle) * right + std::sin(axisAngle) * down;
        // Board z points away from the cameras (the printed side faces them).
        const cv::Vec3d z = rotationAbout(axis, tilt) * forward;
        const cv::Vec3d x = rotationAbout(z, spin) * right;
        const cv::Vec3d target = centre + distance * forward + ox * right + oy * down;
        geometry::RigidTransform pose = frameFromAxes({0, 0, 0}, x, z);
        pose.t = target - pose.R * mid;
        std::vector<cv::Vec3d> world;
        for (const cv::Vec3d& c : corners)
            world.push_back(pose.apply(c));
        BoardPose bp;
        bp.boardToWorld = pose;
        if (!projectAll(world, scene.rig().left, {}, 30 * scale, bp.left) ||
            !projectAll(world, scene.rig().right, scene.rig().leftToRight, 30 * scale, bp.right) ||
            !projectAll(world, *scene.rig().projector, *scene.rig().leftToProjector, 25,
                        bp.projector))
            continue;
        poses.push_back(std::move(bp));
    }
    return poses;
}

} // namespace vl::sim
