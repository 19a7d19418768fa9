// frame_truth.h - the ground truth of one frame, computed from the scene at that frame's pose:
// true veins in the world frame, their visible 2D centrelines per view, the 1-px centreline
// image, and the skin as points with normals.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "hal/io/capture_dir.h"
#include "hal/sim/scene.h"
#include "hal/sim/truth_files.h"

namespace vl::sim {

std::vector<TrueVein> trueVeins(const Scene& scene, const geometry::RigidTransform& pose);

// A 3D centreline point is visible in a view when it projects into the image, the camera's ray
// to it first meets skin, no more than VeinTree::kTraceLengthMm before it, and its contrast is at
// least the visibility floor.
ViewCentrelines trueCentrelines(const Scene& scene, const geometry::RigidTransform& pose,
                                io::View view, const std::vector<TrueVein>& veins);

// 255 on the 8-connected 1-px polylines through the visible points, 0 elsewhere.
cv::Mat centrelineImage(cv::Size size, const ViewCentrelines& centrelines);

// Skin (hand) or plane surface points every `spacingMm`, with outward normals, in the world frame,
// limited to what the left camera sees.
void surfacePoints(const Scene& scene, const geometry::RigidTransform& pose, double spacingMm,
                   std::vector<cv::Vec3f>& points, std::vector<cv::Vec3f>& normals);

} // namespace vl::sim
