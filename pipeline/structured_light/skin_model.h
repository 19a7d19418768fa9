// skin_model.h - the scanned skin surface as something to ask questions of.
//
// The cloud of a scan is resampled onto a regular grid over the left camera image (a height
// field along the left camera's rays): each node holds the 3D surface point and its outward
// normal. Small holes are filled, nothing is extrapolated beyond the scanned area. Queries:
//  - skinAbove(p): the skin point nearest to a point p below (or above) the skin, its normal and
//    p's depth below the skin along that normal - the depth of a vein;
//  - alongRay(origin, direction): the first skin point on a ray - where a projector pixel lands.
// A model is immutable once built: share it between threads as shared_ptr<const SkinModel>.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/camera_model.h"

namespace vl::structured_light {

struct SkinCloud;
class SkinModelBuilder;

struct SkinModelParams {
    // Grid spacing over the left image, pixels (4 = one node per 0.6 mm at 350 mm).
    int gridStepPx = 4;
    // A node needs this many points in its cell.
    int minPointsPerNode = 3;
    // Hole filling: passes, and the neighbours of 8 a missing node needs to be filled (5 fills
    // holes and inward corners but does not grow the surface past its edges).
    int fillPasses = 3;
    int fillMinNeighbours = 5;
    // A node whose depth differs from the median of its neighbours by more than this is an
    // outlier the reconstruction missed, mm.
    double nodeOutlierMm = 2.0;
    // skinAbove answers for points at most this far from the surface, mm.
    double maxQueryDistanceMm = 30.0;

    bool operator==(const SkinModelParams&) const = default;
};

struct SurfacePoint {
    cv::Vec3d point;     // left camera frame, mm
    cv::Vec3d normal;    // unit, out of the skin (towards the cameras)
    double distance = 0; // skinAbove: depth of the query point below the skin (negative above);
                         // alongRay: distance along the (unit) ray
};

class SkinModel {
public:
    SkinModel() = default;
    // From a reconstruction's cloud (leftDepth, plus points from the right view only) seen by
    // the left camera `left`. One-off; a scanner keeps a SkinModelBuilder instead.
    static SkinModel build(const SkinCloud& cloud, const geometry::CameraModel& left,
                           const SkinModelParams& params);
    // From 3D points alone (left camera frame), e.g. a cloud read from a PLY file.
    static SkinModel build(const std::vector<cv::Point3f>& points,
                           const geometry::CameraModel& left, const SkinModelParams& params);

    [[nodiscard]] bool empty() const { return validNodes_ == 0; }
    [[nodiscard]] int validNodes() const { return validNodes_; }
    [[nodiscard]] cv::Size gridSize() const { return z_.size(); }
    [[nodiscard]] const geometry::CameraModel& camera() const { return camera_; }

    // The skin point nearest to p (left frame), found by iterating the foot of the
    // perpendicular on the local tangent plane; nothing outside the scanned area or further
    // than maxQueryDistanceMm.
    [[nodiscard]] std::optional<SurfacePoint> skinAbove(const cv::Vec3d& p) const;
    // The first skin point along the ray origin + t direction, t > 0 (left frame).
    [[nodiscard]] std::optional<SurfacePoint> alongRay(const cv::Vec3d& origin,
                                                       const cv::Vec3d& direction) const;
    // The surface seen through a left camera pixel (bilinear between nodes).
    [[nodiscard]] std::optional<SurfacePoint> atPixel(cv::Point2d pixel) const;

private:
    friend class SkinModelBuilder;
    [[nodiscard]] bool sample(cv::Point2d pixel, cv::Vec3d& point, cv::Vec3d& normal,
                              double& z) const;
    [[nodiscard]] bool sampleDepth(cv::Point2d pixel, double& z) const; // sample()'s z only
    // visit(i, j, weight, z) for each scanned node of the pixel's bilinear cell; returns the
    // sum of their weights (0 beyond the grid).
    template <typename Visit>
    double visitCell(cv::Point2d pixel, Visit&& visit) const;
    void tileAt(cv::Point2d pixel, double& nearZ, double& steep) const;

    geometry::CameraModel camera_;
    SkinModelParams params_;
    int step_ = 4;
    int validNodes_ = 0;
    double minZ_ = 0, maxZ_ = 0;
    // Per tile of kTileNodes x kTileNodes nodes, over the cells touching the tile or one of its
    // eight neighbours: the nearest node depth (+inf: no node) and the steepest depth step
    // between two nodes of a cell; what lets alongRay() take long steps. Padded by one tile.
    static constexpr int kTileNodes = 8;
    cv::Mat tileNearZ_, tileSteepest_; // CV_64F
    cv::Mat z_;                        // CV_64F node depth (left camera z), NaN = none
    cv::Mat point_;                    // CV_64FC3 node surface point
    cv::Mat normal_;                   // CV_64FC3 node normal
};

} // namespace vl::structured_light
