// synthetic_scan.h - renders what a camera records of the Gray-code sequence, for tests with
// an exact truth: each camera pixel is supersampled, each sample looks up the projector pixel it
// sees through a caller-given mapping, then optics blur, scattered light and noise are added.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/rig.h"
#include "pipeline/structured_light/gray_code_pattern.h"

namespace vl::test {

// What one camera sample sees: the projector coordinate (pixel centres at integers) and the
// surface's reflectance towards the camera (albedo x shading), or nothing (not lit).
struct SampleHit {
    cv::Point2d projector;
    double reflectance = 1.0;
};
using SampleMapping = std::function<std::optional<SampleHit>(cv::Point2d cameraPixel)>;

struct SyntheticOptions {
    int supersample = 3;         // samples per camera pixel along each axis
    double blurSigmaPx = 0.6;    // camera optics (Gaussian), camera pixels
    double whiteLevel = 200.0;   // camera level of a projector-white pixel at reflectance 1
    double blackLevel = 0.04;    // projector black relative to white
    double ambient = 6.0;        // constant light, camera levels
    double globalFraction = 0.0; // scattered light: this share of the mean projected light
    double globalRadiusPx = 0.0; // 0 = uniform over the lit area, else a Gaussian of this sigma
    double noiseSigma = 1.0;     // camera noise, levels
    uint64_t seed = 1;
};

// The images in GrayCodeLayout::patternAt order (CV_8UC1, cameraSize).
std::vector<cv::Mat> renderSequence(const structured_light::GrayCodeLayout& layout,
                                    cv::Size cameraSize, const SampleMapping& mapping,
                                    const SyntheticOptions& options);

// The same for any axes (shift, bits), e.g. OpenCV's scheme.
std::vector<cv::Mat> renderSequence(const structured_light::GrayAxis& columns,
                                    const structured_light::GrayAxis& rows, cv::Size cameraSize,
                                    const SampleMapping& mapping, const SyntheticOptions& options);

// Where a ray meets a surface: distance along the (unit) direction and the surface normal.
struct SurfaceHit {
    double distance = 0.0;
    cv::Vec3d normal;
};

// A surface in the left camera frame (mm), intersected by rays.
struct Surface {
    std::function<std::optional<SurfaceHit>(const cv::Vec3d& origin, const cv::Vec3d& direction)>
        intersect;
};

// A plane through `point` with normal `normal` (left camera frame, mm).
Surface planeSurface(const cv::Vec3d& point, const cv::Vec3d& normal);
// A sphere (centre, radius), the near side.
Surface sphereSurface(const cv::Vec3d& centre, double radius);

// The mapping of one view of `rig` (left or right camera) looking at `surface` lit by the
// rig's projector; the reflectance is Lambertian towards the projector.
SampleMapping rigMapping(const geometry::Rig& rig, bool rightView, const Surface& surface);

// A rig like the device's: two cameras 1280x1024 and a 1280x720 projector between them and below
// the baseline, converging on a point at `workingDistanceMm`. A smaller `cameraSize` scales the
// cameras and the projector alike (same fields of view), for fast tests.
geometry::Rig syntheticRig(cv::Size cameraSize = {1280, 1024}, double workingDistanceMm = 350.0);

} // namespace vl::test
