// skin_model_builder.h - builds SkinModels over one left camera, keeping what does not change
// between scans (the grid, the nodes' rays) and its working buffers, so that a scan allocates
// only the model it returns.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/camera_model.h"
#include "pipeline/structured_light/skin_model.h"

namespace vl::structured_light {

struct SkinCloud;

class SkinModelBuilder {
public:
    SkinModelBuilder(const geometry::CameraModel& left, const SkinModelParams& params);

    // The model of a reconstruction's cloud: its left depth map, plus the points beyond
    // cloud.stats.leftPoints (right view only), projected into the left camera.
    SkinModel build(const SkinCloud& cloud);
    // The model of 3D points alone (left camera frame).
    SkinModel build(std::span<const cv::Point3f> points);

private:
    void clear();
    void add(double px, double py, float z);
    void addPoints(std::span<const cv::Point3f> points);
    [[nodiscard]] double nodePixel(int i) const { return i * step_ + (step_ - 1) / 2.0; }
    [[nodiscard]] double nodeDepth(size_t at) const;
    SkinModel finish();

    geometry::CameraModel camera_;
    SkinModelParams params_;
    int step_ = 4;
    cv::Size grid_;
    std::vector<cv::Point2f> nodeRays_; // normalised undistorted coordinates per node
    // Per node, sums of the least-squares plane z = a + b dx + c dy through its cell's points
    // (dx, dy from the node's pixel): n, sx, sy, sxx, sxy, syy, sz, sxz, syz.
    std::vector<std::array<float, 9>> sums_;
    cv::Mat depth_, scratch_;          // CV_64F node depths: current and the next pass
    cv::Mat tileNearZ_, tileSteepest_; // the model's tile maps before their 3x3 neighbourhood
};

} // namespace vl::structured_light
