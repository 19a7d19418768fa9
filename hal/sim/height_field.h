// height_field.h - a smooth surface z = -h(u, v) sampled on a regular grid, with exact ray
// intersection and closest-point queries on its bicubic interpolant.
//
// The simulator defines the skin (and the plane targets) as this interpolant: rendering, ground
// truth and the tests' surface queries all evaluate the same function, so "the skin" means one
// thing everywhere. Local frame: u, v in the reference plane, z pointing away from the cameras,
// so a surface point is (u, v, -h) and larger h is closer to the rig.
#pragma once

#include <functional>
#include <vector>

#include <opencv2/core.hpp>

namespace vl::sim {

struct SurfaceSample {
    double h = 0;  // height
    double hu = 0; // dh/du
    double hv = 0; // dh/dv
};

class HeightField {
public:
    HeightField() = default;
    // Samples `height(u, v)` on the grid u = u0 + i*step (i < nu), v = v0 + j*step (j < nv).
    HeightField(double u0, double v0, double step, int nu, int nv,
                const std::function<double(double, double)>& height);

    [[nodiscard]] bool empty() const { return h_.empty(); }
    // Catmull-Rom bicubic interpolant (C1) and its exact derivatives; indices clamp at the border.
    [[nodiscard]] SurfaceSample sample(double u, double v) const;
    [[nodiscard]] double height(double u, double v) const;
    [[nodiscard]] cv::Vec3d point(double u, double v) const { return {u, v, -height(u, v)}; }
    // Unit normal pointing out of the surface, towards the cameras (-z side).
    [[nodiscard]] cv::Vec3d normal(double u, double v) const;
    [[nodiscard]] static cv::Vec3d normalOf(const SurfaceSample& s);

    // First crossing of the ray o + t*d (local frame, |d| = 1) into the surface with t in
    // [tMin, tMax], refined to 1e-9 mm. `hint` (a neighbouring ray's t, or < 0) lets the march
    // start close to the answer. Rays must point down (d.z > 0).
    [[nodiscard]] bool intersect(const cv::Vec3d& o, const cv::Vec3d& d, double tMin, double tMax,
                                 double& t, double hint = -1) const;
    // (u, v) of the surface point closest to p (Gauss-Newton from the point above p).
    [[nodiscard]] cv::Vec2d closestUv(const cv::Vec3d& p) const;

    [[nodiscard]] double minHeight() const { return minH_; }
    [[nodiscard]] double maxHeight() const { return maxH_; }
    [[nodiscard]] cv::Rect2d bounds() const {
        return {u0_, v0_, step_ * (nu_ - 1), step_ * (nv_ - 1)};
    }

private:
    [[nodiscard]] double g(const cv::Vec3d& o, const cv::Vec3d& d, double t) const {
        return o[2] + t * d[2] + height(o[0] + t * d[0], o[1] + t * d[1]);
    }
    // Highest point of the interpolant over a coarse cell: lets a ray start its march just
    // above the surface it can meet instead of at the top of the whole slab.
    void buildCoarse();

    double u0_ = 0, v0_ = 0, step_ = 1, inv_ = 1;
    int nu_ = 0, nv_ = 0;
    std::vector<float> h_;
    double minH_ = 0, maxH_ = 0;
    // Two levels of maxima: cells of kCoarse samples, and blocks of kCoarse^2 samples.
    struct MaxLevel {
        int cells = 1; // samples per cell side
        int cu = 0, cv = 0;
        std::vector<float> max;
    };
    [[nodiscard]] double levelMax(const MaxLevel& level, double ua, double va, double ub,
                                  double vb) const;
    static constexpr int kCoarse = 12;
    MaxLevel fine_, coarse_;
};

} // namespace vl::sim
