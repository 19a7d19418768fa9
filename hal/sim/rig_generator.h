// rig_generator.h - a random but realistic stereo rig with a projector, one per seed.
//
// Two 1280x1024 cameras with 12 mm lenses on 5.2 um pixels (fx about 2300 px), about 100 mm
// apart and converging on a point about 350 mm away, each with its own small mounting errors
// and a real barrel distortion; a projector between them (offset below the baseline) with its
// own intrinsics, distortion and pose. Sizes other than 1280x1024 scale the focal length, so a
// small test rig sees the same scene at a coarser resolution.
#pragma once

#include <opencv2/core.hpp>

#include "hal/sim/sim_random.h"
#include "pipeline/geometry/rig.h"

namespace vl::sim {

struct RigLayout {
    geometry::Rig rig;                      // world = left camera frame
    geometry::RigidTransform centreToWorld; // rig-centre frame (midway between the cameras,
                                            // z along the bisector, x along the baseline)
    cv::Vec3d aim;                          // the point the cameras converge on (world)
    double workingDistanceMm = 350;
};

RigLayout generateRig(SimRandom& rng, cv::Size cameraSize, cv::Size projectorSize);

// A frame whose axes are the given (orthonormalised) x and z directions expressed in the
// parent, and whose origin is `origin` in the parent: returns frame -> parent.
geometry::RigidTransform frameFromAxes(const cv::Vec3d& origin, const cv::Vec3d& xAxis,
                                       const cv::Vec3d& zAxis);
// Rotation by `angle` (radians) about unit `axis` (Rodrigues).
cv::Matx33d rotationAbout(const cv::Vec3d& axis, double angle);

} // namespace vl::sim
