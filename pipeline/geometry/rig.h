// rig.h - the calibrated rig: two cameras and (once calibrated) the projector.
#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "pipeline/geometry/camera_model.h"

namespace vl::geometry {

// X_to = R * X_from + t (millimetres).
struct RigidTransform {
    cv::Matx33d R = cv::Matx33d::eye();
    cv::Vec3d t{0, 0, 0};

    [[nodiscard]] cv::Vec3d apply(const cv::Vec3d& x) const { return R * x + t; }
    [[nodiscard]] RigidTransform inverse() const { return {R.t(), -(R.t() * t)}; }
    // (this after other): X -> this(other(X)).
    [[nodiscard]] RigidTransform after(const RigidTransform& other) const {
        return {R * other.R, R * other.t + t};
    }
    // Optical centre of the "to" frame, expressed in the "from" frame.
    [[nodiscard]] cv::Vec3d centre() const { return -(R.t() * t); }
};

// Everything calib.yaml holds. The world frame is the left camera frame.
struct Rig {
    CameraModel left;
    CameraModel right;
    RigidTransform leftToRight;
    std::optional<CameraModel> projector;
    std::optional<RigidTransform> leftToProjector;

    [[nodiscard]] bool hasProjector() const {
        return projector.has_value() && leftToProjector.has_value();
    }
    [[nodiscard]] double baselineMm() const { return cv::norm(leftToRight.t); }
};

} // namespace vl::geometry
