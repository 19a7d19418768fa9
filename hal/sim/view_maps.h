// view_maps.h - the one-off precompute of a view: per pixel, where its ray meets the scene and
// how much light of each source (LED ring, room, projector) reaches the sensor from there.
//
// The NIR image of any exposure is then a weighted sum of these maps plus sensor noise (see
// frame_composer.h), which is what makes live rendering cheap. The same pass also produces the
// per-view ground truth (hand mask, vein mask, range to the surface).
#pragma once

#include <stop_token>

#include <opencv2/core.hpp>

#include "hal/io/capture_dir.h"
#include "hal/sim/scene.h"
#include "pipeline/geometry/rig.h"

namespace vl::sim {

// A camera or the projector, as something that casts rays into the scene.
struct Viewpoint {
    geometry::CameraModel model;
    geometry::RigidTransform worldToView;
    int sensor = -1; // 0 left camera, 1 right camera, -1 the projector
};
Viewpoint cameraViewpoint(const Scene& scene, io::View view);
Viewpoint projectorViewpoint(const Scene& scene);

// Undistorted normalised coordinates of every pixel centre of a viewpoint (CV_64FC2): computed
// once per viewpoint and reused for every pose of the object.
class ViewRays {
public:
    ViewRays() = default;
    explicit ViewRays(const geometry::CameraModel& model);
    [[nodiscard]] const cv::Mat& normalized() const { return normalized_; }
    [[nodiscard]] cv::Vec2d at(int x, int y) const { return normalized_.at<cv::Vec2d>(y, x); }

private:
    cv::Mat normalized_;
};

struct ViewMapsRequest {
    bool shading = true;      // the light maps (cameras only)
    bool groundTruth = false; // hand / vein masks, range, transmission
    // Range map of the projector (its own ViewMaps::range) for projector shadows; without it
    // nothing is in the projector's shadow.
    const cv::Mat* projectorRange = nullptr;
    int boardSupersampling = 4; // n x n samples per pixel of the chessboard's albedo
    // Rows over OpenCV's thread pool; false: all in the calling thread (a background thread at
    // low priority must not hand its work to the pool's normal-priority threads).
    bool parallel = true;
    // Once a stop is requested, the remaining rows are skipped: the maps are then incomplete
    // and the caller throws them away.
    std::stop_token stop;
};

struct ViewMaps {
    cv::Size size;
    // Light maps, CV_32F, sensor fixed-pattern gain (vignetting, PRNU) included:
    cv::Mat nir;             // radiance with the LED ring fully on
    cv::Mat ambient;         // radiance under the room light
    cv::Mat projGain;        // radiance per unit of projector level at (projU, projV); 0 = unlit
    cv::Mat projScatterGain; // the same for the light scattered under the skin (skin only)
    cv::Mat projU, projV;    // projector pixel coordinates of the surface point
    // The same as bilinear taps, ready for the live render: index of the top-left tap in a
    // continuous projector-size image (CV_32S) and the two weights in 1/65535 (CV_16UC2); and
    // for the half-size image of the light scattered under the skin.
    cv::Mat projTap, projFrac, scatterTap, scatterFrac;
    cv::Mat offset; // fixed-pattern offset, DN (DSNU and hot pixels)
    // Ground truth:
    cv::Mat range;        // CV_32F distance along the ray (mm); NaN where nothing is hit
    cv::Mat handMask;     // CV_8U 255 where the ray meets skin
    cv::Mat veinMask;     // CV_8U 255 where it passes through a vein above the visibility floor
    cv::Mat veinTubeMask; // CV_8U 255 where it passes through any vein
    cv::Mat transmission; // CV_32F darkening by the veins alone (1 = none)
    cv::Mat projLit;      // CV_32F share of the pixel lit by the projector (frame and shadow)
};

// `objectPose` is the object frame -> world transform for this frame (the rest pose or a moved
// one; the table stays at the rest pose).
ViewMaps computeViewMaps(const Scene& scene, const Viewpoint& viewpoint, const ViewRays& rays,
                         const geometry::RigidTransform& objectPose,
                         const ViewMapsRequest& request);

} // namespace vl::sim
