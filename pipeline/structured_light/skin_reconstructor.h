// skin_reconstructor.h - decoded views -> a skin point cloud in the left camera frame.
//
// Three ways to a 3D point, fused:
//  - each camera against the projector: the camera ray meets the projector ray of the pixel's
//    sub-stripe (u, v) (least squares in the projector image, so the coordinate along the
//    epipolar line decides the depth and the other one checks the code). Every left pixel, and
//    the right pixels whose code cell the left does not see;
//  - left against right by equal codes through a hash (the seed paper's way): a table indexed
//    by code cell holds, per cell and view, an affine map from (u, v) to the image, fitted over
//    the cell's pixels, so both views give the position of exactly the same projector point to
//    a fraction of a pixel. By default one stereo point per cell checks the projector depth of
//    the left pixels of that cell (a wrong code shows as a disagreement); with stereoPerPixel
//    every left pixel gets its own stereo depth, fused with its projector depth by their
//    variances; without a projector calibration the stereo depths are the result.
// A pixel whose projector and stereo depths disagree is an outlier and dropped; so is a point
// that none of its neighbours agrees with.
//
// The reconstructor owns its tables (rays per pixel, the cell hash); a scan of the same sizes
// allocates nothing but the output cloud's growth.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/structured_light/decoded_view.h"
#include "pipeline/structured_light/gray_code_pattern.h"
#include "pipeline/structured_light/ray_table.h"

namespace vl::structured_light {

struct ReconstructionParams {
    bool useProjector = true; // camera-projector triangulation (needs the projector calibration)
    bool useStereo = true;    // left-right by equal codes (needs both views)
    bool addRightOnly = true; // right-projector points where the left does not see the cell
    // Stereo depth for every left pixel (fused with the projector depth), not only per cell:
    // slightly more precise where the camera baseline is the longer one, about twice the time.
    bool stereoPerPixel = false;
    // Pixels are used only when their coordinate across the baseline is sub-stripe (not the
    // stripe centre): a stripe-centre coordinate is a 0.3-pixel RMS error by itself.
    bool requirePrecise = true;
    // The reprojection error across the epipolar line (projector or right image) above which
    // the pixel's other code is wrong, pixels.
    double maxEpipolarErrorPx = 1.5;
    // Projector and stereo depth of a pixel further apart than this: an outlier, mm.
    double maxDisagreementMm = 0.8;
    // Depth range of the scene, mm (left camera z).
    double minDepthMm = 100.0;
    double maxDepthMm = 1000.0;
    // A cell's affine map needs this many right pixels.
    int minCellPixels = 3;
    // Isolated points: a point needs this many of its 8 neighbours within the tolerance, which
    // grows with the depth step a surface of up to maxSlopeDeg makes between two pixels.
    int minAgreeingNeighbours = 2;
    double neighbourToleranceMm = 0.5;
    double maxSlopeDeg = 75.0;
    // Noise of a sub-stripe coordinate, projector pixels, and of a camera position, pixels:
    // the weights of the projector and stereo depths in the fusion.
    double projectorNoisePx = 0.05;
    double cameraNoisePx = 0.05;

    bool operator==(const ReconstructionParams&) const = default;
};

struct ReconstructionStats {
    int leftDecoded = 0;          // decoded left pixels
    int leftPoints = 0;           // left pixels with a point
    int stereoFused = 0;          // ... with a projector and a per-pixel stereo depth, fused
    int stereoChecked = 0;        // ... with a projector depth confirmed by its cell's stereo
    int stereoCells = 0;          // code cells with a stereo point
    int rejectedCoarse = 0;       // no sub-stripe coordinate across the baseline
    int rejectedEpipolar = 0;     // code inconsistent with the epipolar geometry
    int rejectedDisagreement = 0; // projector and stereo depth disagree
    int rejectedIsolated = 0;     // no neighbour agrees
    int rightOnlyPoints = 0;      // right-projector points for cells the left does not see
};

struct SkinCloud {
    std::vector<cv::Point3f> points; // left camera frame, mm
    cv::Mat leftDepth;               // CV_32F left camera z per left pixel (mm), NaN = none
    ReconstructionStats stats;
};

class SkinReconstructor {
public:
    // `columns`/`rows`: the axes the views were decoded with. The projector is optional; without
    // it only stereo points are made.
    SkinReconstructor(const geometry::Rig& rig, const GrayAxis& columns, const GrayAxis& rows,
                      const ReconstructionParams& params);

    [[nodiscard]] const ReconstructionParams& params() const { return params_; }

    // Either view may be null (not scanned). Errors: a view whose size is not its camera's,
    // or nothing to triangulate with (bad input).
    Status reconstruct(const DecodedView* left, const DecodedView* right, SkinCloud& out);

private:
    // Per code cell, the moments of its right pixels for the least-squares affine map
    // x = x0 + xu du + xv dv, y = y0 + yu du + yv dv, with du, dv, x, y relative to the first
    // pixel seen in the cell (so that float sums keep their precision).
    struct CellMoments {
        float n = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
        float sx = 0, sy = 0, sux = 0, svx = 0, suy = 0, svy = 0;
        float xref = 0, yref = 0, uref = 0, vref = 0;
    };
    struct CellMap { // per code cell: the affine map (u, v) -> right pixel; x0 NaN = none
        float x0, xu, xv, y0, yu, yv, uref, vref;
    };
    struct PathResult {
        float lambda = 0;      // distance along the (non-unit) ray (x, y, 1): the camera z
        float information = 0; // 1 / variance of lambda
        bool ok = false;
    };
    void fitCells(const DecodedView& view, std::vector<CellMap>& maps, std::vector<int>& touched);
    void stereoPerCell();
    [[nodiscard]] PathResult viaProjector(const cv::Point2f& ray, const cv::Matx33f& R,
                                          const cv::Vec3f& t, float u, float v, uint8_t flags,
                                          ReconstructionStats& stats) const;
    [[nodiscard]] PathResult viaRight(const cv::Point2f& ray, float u, float v, int cell,
                                      ReconstructionStats& stats) const;
    int filterIsolated(cv::Mat& depth, double focalPx) const;
    void addRightOnly(const DecodedView& right, SkinCloud& out);

    geometry::Rig rig_;
    GrayAxis columns_, rows_;
    ReconstructionParams params_;
    RayTable leftRays_, rightRays_, projectorRays_;
    // Transforms used per pixel, in float: left->projector, left->right, right->projector,
    // right->left.
    cv::Matx33f rLP_, rLR_, rRP_, rRL_;
    cv::Vec3f tLP_, tLR_, tRP_, tRL_;
    float projectorFocal_ = 1, rightFocal_ = 1;

    // The hash: one slot per code cell (dense: a perfect hash of the code word). The moments
    // are summed for one view at a time; the maps of both views are kept, and the cells each
    // view touched, so that the next scan clears only those.
    std::vector<CellMoments> moments_;
    std::vector<CellMap> leftMaps_, rightMaps_;
    std::vector<int> leftTouched_, rightTouched_;
    // Per cell: its stereo point's depth against the projector depth of the same projector
    // point at the same left image position: 0 unknown, 1 agree, 2 disagree.
    std::vector<uint8_t> cellCheck_;
    std::vector<uint16_t> leftCellCount_;
    cv::Mat rightDepth_; // CV_32F, right-only points
};

} // namespace vl::structured_light
