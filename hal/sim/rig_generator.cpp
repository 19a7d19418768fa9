// rig_generator.cpp - cameras and projector placed in the rig-centre frame, then expressed in the
// left camera frame (the world of the capture format).
#include "hal/sim/rig_generator.h"

#include <cmath>
#include <numbers>

#include <opencv2/calib3d.hpp>

namespace vl::sim {

using geometry::CameraModel;
using geometry::RigidTransform;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// A small random rotation: each axis N(0, sigma).
cv::Matx33d jitter(SimRandom& rng, double sigmaRad) {
    const double rx = rng.normal(0, sigmaRad);
    const double ry = rng.normal(0, sigmaRad);
    const double rz = rng.normal(0, sigmaRad);
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(rx, ry, rz), R);
    return R;
}

CameraModel cameraIntrinsics(SimRandom& rng, cv::Size size) {
    CameraModel c;
    c.size = size;
    const double scale = size.width / 1280.0;
    // 12 mm lens, 5.2 um pixels: 2307.7 px, with a focus/lens tolerance of +-2 %.
    const double fx = 12.0 / 0.0052 * scale * rng.uniform(0.98, 1.02);
    const double aspect = 1 + rng.normal(0, 0.001);
    const double cxOff = rng.normal(0, 10 * scale);
    const double cyOff = rng.normal(0, 10 * scale);
    c.K = cv::Matx33d(fx, 0, (size.width - 1) / 2.0 + cxOff, 0, fx * aspect,
                      (size.height - 1) / 2.0 + cyOff, 0, 0, 1);
    // A real 12 mm machine-vision lens: mild barrel distortion (1-3 % at the corners).
    const double k1 = rng.uniform(-0.2, -0.06);
    const double k2 = rng.uniform(0.0, 0.25);
    const double p1 = rng.normal(0, 4e-4);
    const double p2 = rng.normal(0, 4e-4);
    const double k3 = rng.uniform(-0.1, 0.1);
    c.dist = {k1, k2, p1, p2, k3};
    return c;
}

CameraModel projectorIntrinsics(SimRandom& rng, cv::Size size) {
    CameraModel c;
    c.size = size;
    const double scale = size.width / 1280.0;
    const double fx = rng.uniform(1900, 2150) * scale;
    const double aspect = 1 + rng.normal(0, 0.002);
    const double cxOff = rng.normal(0, 8 * scale);
    // Projectors shift their image up or down (lens offset); a moderate one here.
    const double cy = size.height * rng.uniform(0.5, 0.62);
    c.K = cv::Matx33d(fx, 0, (size.width - 1) / 2.0 + cxOff, 0, fx * aspect, cy, 0, 0, 1);
    const double k1 = rng.uniform(-0.06, 0.03);
    const double k2 = rng.uniform(-0.05, 0.05);
    const double p1 = rng.normal(0, 3e-4);
    const double p2 = rng.normal(0, 3e-4);
    c.dist = {k1, k2, p1, p2, 0.0};
    return c;
}

// world->device for a device at `position` (centre frame) looking at `target`, x roughly along
// the centre frame's x, with mounting error `err` applied in the device frame.
RigidTransform lookAt(const cv::Vec3d& position, const cv::Vec3d& target, const cv::Matx33d& err) {
    const cv::Vec3d z = cv::normalize(target - position);
    const RigidTransform deviceToCentre = frameFromAxes(position, {1, 0, 0}, z);
    const RigidTransform withError{deviceToCentre.R * err, deviceToCentre.t};
    return withError.inverse(); // centre -> device
}

} // namespace

cv::Matx33d rotationAbout(const cv::Vec3d& axis, double angle) {
    cv::Matx33d R;
    cv::Rodrigues(cv::normalize(axis) * angle, R);
    return R;
}

RigidTransform frameFromAxes(const cv::Vec3d& origin, const cv::Vec3d& xAxis,
                             const cv::Vec3d& zAxis) {
    const cv::Vec3d z = cv::normalize(zAxis);
    const cv::Vec3d x = cv::normalize(xAxis - xAxis.dot(z) * z);
    const cv::Vec3d y = z.cross(x);
    const cv::Matx33d R(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
    return {R, origin};
}

RigLayout generateRig(SimRandom& rng, cv::Size cameraSize, cv::Size projectorSize) {
    RigLayout out;
    const double baseline = rng.uniform(90, 110);
    const double distance = rng.uniform(330, 370);
    out.workingDistanceMm = distance;
    const cv::Vec3d aimC(0, 0, distance);
    const cv::Vec3d leftC(-baseline / 2, 0, 0), rightC(baseline / 2, 0, 0);
    // Each camera converges on the aim point, within about a degree.
    const cv::Matx33d errL = jitter(rng, 0.7 * kDeg);
    const cv::Matx33d errR = jitter(rng, 0.7 * kDeg);
    const RigidTransform centreToLeft = lookAt(leftC, aimC, errL);
    const RigidTransform centreToRight = lookAt(rightC, aimC, errR);
    // Projector: between the cameras, 30-50 mm below the baseline, aimed near the aim point.
    const double px = rng.uniform(-8, 8);
    const double py = rng.uniform(30, 50);
    const double pz = rng.uniform(-15, 5);
    const double ax = rng.normal(0, 5);
    const double ay = rng.normal(0, 5);
    const cv::Matx33d errP = jitter(rng, 0.5 * kDeg);
    const RigidTransform centreToProj = lookAt({px, py, pz}, aimC + cv::Vec3d(ax, ay, 0), errP);

    const RigidTransform centreToWorld = centreToLeft;
    const RigidTransform worldToCentre = centreToWorld.inverse();
    out.centreToWorld = centreToWorld;
    out.aim = centreToWorld.apply(aimC);
    out.rig.left = cameraIntrinsics(rng, cameraSize);
    out.rig.right = cameraIntrinsics(rng, cameraSize);
    out.rig.leftToRight = centreToRight.after(worldToCentre);
    out.rig.projector = projectorIntrinsics(rng, projectorSize);
    out.rig.leftToProjector = centreToProj.after(worldToCentre);
    return out;
}

} // namespace vl::sim
