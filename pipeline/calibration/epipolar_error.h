// epipolar_error.h - how far matched points lie from each other's epipolar lines.
//
// Points are undistorted first and measured in the pixels of each camera's ideal (distortion-
// free) image, so the figure is in pixels of the images the engineer knows. Per match, the
// distance of point b to the epipolar line of point a and of a to the line of b are averaged;
// this is what OpenCV's stereo sample reports as the "average epipolar error" per image.
#pragma once

#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/camera_model.h"
#include "pipeline/geometry/rig.h"

namespace vl::calibration {

// The fundamental matrix between the ideal images of a and b (x_b^T F x_a = 0), from the
// calibrated pose a -> b.
cv::Matx33d fundamentalMatrix(const geometry::CameraModel& a, const geometry::CameraModel& b,
                              const geometry::RigidTransform& aToB);

// One distance per match (pixels), as described above. `pa` and `pb` have the same length.
std::vector<double> epipolarDistances(const geometry::CameraModel& a,
                                      const geometry::CameraModel& b,
                                      const geometry::RigidTransform& aToB,
                                      std::span<const cv::Point2f> pa,
                                      std::span<const cv::Point2f> pb);

} // namespace vl::calibration
