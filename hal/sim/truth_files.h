// truth_files.h - the file formats of a simulated capture's ground truth (DIR/gt/, see
// docs/simulator.md): true veins (veins.json, the spec's schema plus extra keys), the true 2D
// centrelines per view, and the skin as a PLY point cloud.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"

namespace vl::sim {

// One true vein in the world (left camera) frame at one frame's pose.
struct TrueVein {
    int id = 0;
    int parent = -1;      // -1: a trunk
    int parentIndex = -1; // the parent's point this vein starts at
    std::vector<cv::Vec3d> points;
    std::vector<double> radiusMm;
    std::vector<double> depthMm;  // centreline to the nearest skin point
    std::vector<double> contrast; // peak darkening in NIR (visible where >= the floor)
};

// The true centreline of each vein as seen by one camera: one entry per 3D point (same index),
// the sub-pixel projection where that point is visible (in the image, under the skin the ray
// meets, contrast at least the visibility floor), nullopt elsewhere.
using Centreline2d = std::vector<std::optional<cv::Point2d>>;
using ViewCentrelines = std::vector<Centreline2d>; // one per vein, in veins.json order

std::string formatVeinsJson(const std::vector<TrueVein>& veins, double visibilityFloor);
Expected<std::vector<TrueVein>> readVeinsJson(const std::filesystem::path& path);

std::string formatCentrelinesJson(const ViewCentrelines& left, const ViewCentrelines& right);
Expected<std::array<ViewCentrelines, 2>> readCentrelinesJson(const std::filesystem::path& path);

// Binary little-endian PLY with x y z nx ny nz float32 per vertex.
std::string formatPly(const std::vector<cv::Vec3f>& points, const std::vector<cv::Vec3f>& normals);

// {"R": [9 values, row-major], "T": [3 values]} and back.
nlohmann::json transformToJson(const geometry::RigidTransform& t);
std::optional<geometry::RigidTransform> transformFromJson(const nlohmann::json& j);

} // namespace vl::sim
