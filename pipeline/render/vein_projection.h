// vein_projection.h - the reconstructed veins drawn into the projector's frame: each 3D
// centreline through the projector calibration (its pose and lens), as a band as wide as the
// vein's projected diameter, coloured by depth (depth_colours.h), anti-aliased. The same
// renderer draws `veinlight process`'s projector.png and the daemon's overlay frames.
//
// Why from 3D and not by warping a 2D mask: the projector sees the hand from elsewhere than
// either camera, so only the 3D veins land on the skin where the veins are; their depth gives
// the colour.
//
// Each vein is cut into pieces of about `pieceMm`; each piece is a tapered capsule (the
// projected radius at both ends) whose coverage of a pixel is 1 inside, 0 beyond half a pixel
// outside the edge and linear in between - the area coverage of a straight edge, so edges are
// smooth at any angle. Where veins overlap the nearer-to-the-centre coverage wins with its
// colour. Buffers are allocated at construction: draw() allocates nothing.
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/stereo/vein_set.h"

namespace vl::render {

struct VeinProjectionParams {
    double widthScale = 1.0; // drawn width = widthScale x the projected vein diameter
    // ... and x this for a vein seen but not measured in depth (VeinFrame::unmeasured): placed
    // at the frame's vein depth, its line lies off by about 1.1-1.2 px per millimetre of depth
    // error, so a narrower band stays on the vein (and reads as the less certain line). On 38
    // simulated hands 1 / 0.8 / 0.65: drawn pixels within 1 px of the footprint 0.904 / 0.909 /
    // 0.910, true centreline drawn within 2 px 0.759 / 0.757 / 0.755. Since stop 32 the fainter
    // stretches are placed too (MatchParams::unmeasuredMinContrast), whose blurred profiles
    // measure wider than the vein: 0.6 (0.8: 0.9078 / 0.7688, held-out 0.8980 / 0.7506; 0.6:
    // 0.9098 / 0.7660, held-out 0.9013 / 0.7474).
    double unmeasuredWidthScale = 0.6;
    double minWidthPx = 2.0;  // thinner veins are drawn this wide (visible on the skin)
    double pieceMm = 1.5;     // length of the straight pieces a centreline is drawn with
    bool depthColours = true; // false: every vein in `colour`
    cv::Vec3b colour{0, 255, 0};

    bool operator==(const VeinProjectionParams&) const = default;
};

struct ProjectionStats {
    int veins = 0;  // drawn (at least partly inside the frame)
    int pixels = 0; // with any coverage
    double ms = 0;
};

class VeinProjector {
public:
    // Needs the projector's calibration: ErrorKind::BadInput when the rig has none.
    static Expected<VeinProjector> create(const geometry::Rig& rig,
                                          const VeinProjectionParams& params = {});

    [[nodiscard]] cv::Size size() const { return projector_.size; }
    [[nodiscard]] const VeinProjectionParams& params() const { return params_; }

    // Draws the veins into `frame` (CV_8UC3 BGR at the projector's size: (re)created otherwise),
    // black elsewhere; and, when given, the veins seen but not measured in depth
    // (VeinFrame::unmeasured) beside them, in the colour of an unknown depth.
    ProjectionStats draw(const stereo::VeinSet& veins, cv::Mat& frame,
                         const stereo::VeinSet* unmeasured = nullptr);
    // Where a left-camera-frame point lands in the projector, and its distance from it (mm);
    // false when behind it.
    bool project(const cv::Vec3f& point, cv::Point2d& pixel, double& depth) const;
    // The coverage of the last draw (CV_32F, 0..1, projector size).
    [[nodiscard]] const cv::Mat1f& coverage() const { return coverage_; }

private:
    VeinProjector(const geometry::CameraModel& projector, const geometry::RigidTransform& pose,
                  const VeinProjectionParams& params);
    // One set's veins into coverage_ and `frame`; counts the veins drawn.
    void drawSet(const stereo::VeinSet& veins, double widthScale, cv::Mat& frame,
                 ProjectionStats& stats);
    void drawPiece(cv::Point2d a, cv::Point2d b, double ra, double rb, cv::Vec3b ca, cv::Vec3b cb,
                   cv::Mat& frame);

    geometry::CameraModel projector_;
    geometry::RigidTransform leftToProjector_;
    VeinProjectionParams params_;
    cv::Mat1f coverage_;
    cv::Rect dirty_; // what the last draw touched
};

} // namespace vl::render
