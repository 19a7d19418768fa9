// calib_file.h - calib.yaml (shared/spec/capture-format.md), read strictly and written atomically.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"

namespace vl::io {

// What a calib.yaml holds; any part may be absent in a calibration capture's calib.yaml.
struct CalibFile {
    std::optional<cv::Size> leftSize, rightSize, projSize;
    std::optional<geometry::CameraModel> left, right, projector; // full intrinsics
    std::optional<geometry::RigidTransform> leftToRight, leftToProjector;

    // The rig, which needs both cameras and R/T; the projector is included when all of its
    // nodes are present. `where` names the file in the error.
    [[nodiscard]] Expected<geometry::Rig> rig(const std::string& where) const;
};

// Parses and checks every node that is present: shapes, distortion lengths, positive focal
// lengths, proper rotations, sizes. Errors name the file and the node.
Expected<CalibFile> readCalibFile(const std::filesystem::path& path);
// Reads a complete rig (both cameras and R/T required; projector optional).
Expected<geometry::Rig> readRig(const std::filesystem::path& path);

// The YAML text for a rig (OpenCV FileStorage, %YAML:1.0).
std::string formatCalibYaml(const geometry::Rig& rig);
std::string formatCalibYaml(const CalibFile& calib);
Status writeRig(const std::filesystem::path& path, const geometry::Rig& rig);
Status writeCalibFile(const std::filesystem::path& path, const CalibFile& calib);

} // namespace vl::io
