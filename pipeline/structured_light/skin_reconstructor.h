// skin_reconstructor.h - decoded views -> a skin point cloud in the left camera frame.
//
// Three ways to a 3D point, fused per left pixel:
//  - the left camera against the projector: the left ray meets the projector ray of the
//    pixel's sub-stripe (u, v) (least squares in the projector image, so the coordinate along
//    the epipolar line decides the depth and the other one checks the code);
//  - the left against the right camera by equal codes through a hash (the seed paper's way): a
//    table indexed by code cell holds, per cell, an affine map from (u, v) to the right image
//    fitted over the right pixels of that cell, so that every left pixel finds the right
//    position of exactly its own projector point, to a fraction of a pixel;
//  - the right camera against the projector, for right pixels whose code cell the left does not
//    see at all (occluded from the left).
// Where a left pixel has both a projector and a stereo depth they must agree (a wrong code
// shows as a disagreement: the pixel is dropped) and are averaged by their variances. By default
// the stereo depth is computed for one left pixel per code cell and place, and its verdict
// holds for the cell's other left pixels near it (a cell's pixels lie within a few pixels; a
// wrong code puts a pixel far from its cell's true place, where it is checked by itself):
// most of the checking for a fifth of the time. stereoPerPixel fuses at every pixel. Points
// none of whose neighbours agree with them are dropped last.
//
// The reconstructor owns its tables (rays per pixel, the cell hash); a scan of the same sizes
// allocates nothing but the output cloud's growth.
//
// The work is done in two halves (the cells of the right map fit, then bands of image rows),
// phase by phase, each half touching its own state: reconstruct(..., 2) runs the second half
// on a std::jthread scoped inside the call. The result is the same whatever the thread count.
#pragma once

#include <cstdint>
#include <utility>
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
    // A stereo depth at every left pixel, fused with its projector depth, rather than one check
    // per cell and place (slightly more precise where the camera baseline is the longer one,
    // about 25 ms more per scan). Without a projector calibration stereo is always per pixel.
    bool stereoPerPixel = false;
    // A left pixel further than this from the pixel that checked its cell is checked by itself.
    double checkReachPx = 3.0;
    // Pixels are used only when their coordinate along the epipolar line is sub-stripe (not the
    // stripe centre): a stripe-centre coordinate is a 0.3-pixel RMS error by itself.
    bool requirePrecise = true;
    // The reprojection error across the epipolar line (projector or right image) above which
    // the pixel's code is wrong, pixels.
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
    // Noise of a sub-stripe coordinate, projector pixels, and of a stereo camera position,
    // pixels: the weights of the projector and stereo depths in the fusion.
    double projectorNoisePx = 0.05;
    double cameraNoisePx = 0.05;

    bool operator==(const ReconstructionParams&) const = default;
};

struct ReconstructionStats {
    int leftDecoded = 0;          // decoded left pixels
    int leftPoints = 0;           // left pixels with a point
    int fused = 0;                // ... from a projector and a stereo depth that agree
    int checked = 0;              // ... from a projector depth its cell's stereo check confirmed
    int projectorOnly = 0;        // ... from the projector depth alone (no right match)
    int stereoOnly = 0;           // ... from the stereo depth alone
    int rejectedCoarse = 0;       // no sub-stripe coordinate along the epipolar line
    int rejectedEpipolar = 0;     // code inconsistent with the epipolar geometry
    int rejectedDisagreement = 0; // projector and stereo depth disagree
    int rejectedIsolated = 0;     // no neighbour agrees
    int rightOnlyPoints = 0;      // right-projector points for cells the left does not see
    int stereoCells = 0;          // code cells with a fitted right map
};

struct SkinCloud {
    std::vector<cv::Point3f> points; // left camera frame, mm: the left pixels' points first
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
    [[nodiscard]] const RayTable& leftRays() const { return leftRays_; }

    // Either view may be null (not scanned). Errors: a view whose size is not its camera's,
    // or nothing to triangulate with (bad input). `threads` 2: the second half on a thread of
    // its own, joined before returning (one thread is used when it cannot be started).
    Status reconstruct(const DecodedView* left, const DecodedView* right, SkinCloud& out,
                       int threads = 1);
    // Allocates what reconstruct() of both views into `out` uses and writes it once (see
    // SkinScanner::prepare).
    void prepare(SkinCloud& out);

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
    // One view against another device: the rotation and translation into its frame, its focal
    // length, and the epipolar tolerance in its normalised coordinates.
    struct Pair {
        float R[9];
        float t[3];
        float focal = 1;
    };
    static Pair makePair(const geometry::RigidTransform& T, const geometry::CameraModel& to);

    // The phases of a scan; within one, half 0 and half 1 touch disjoint state.
    enum Phase { kFit, kLeft, kMarkLeft, kEmitLeft, kEmitRight, kPhases };
    struct Scan { // one scan's inputs, fixed before the phases run
        const DecodedView* left = nullptr;
        const DecodedView* right = nullptr;
        SkinCloud* out = nullptr;
        bool projector = false, stereo = false, rightOnly = false;
        int splitCell = 0;             // fit: half 0 takes the cells below it
        int leftMid = 0, rightMid = 0; // bands: half 0 takes the rows above
    };
    void runPhase(int phase, int half);
    void endPhase(int phase); // between phases, on one thread; never allocates
    void fitRightCells(const DecodedView& right, int half);
    void triangulateLeft(const DecodedView& left, int half);
    void rightOnlyDepth(const DecodedView& right, int half);
    // Marks the isolated points of rows [y0, y1) of a depth map in `removed` (only in `rows`
    // marked non-zero, when given); returns the points kept.
    int markIsolated(const cv::Mat& depth, double focalPx, cv::Mat& removed, int y0, int y1,
                     const std::vector<uint8_t>* rows, int& removedCount) const;
    void emitLeft(int half);
    void emitRight(int half);
    [[nodiscard]] std::pair<int, int> band(int half, int rows, int mid) const {
        return half == 0 ? std::pair{0, mid} : std::pair{mid, rows};
    }

    geometry::Rig rig_;
    GrayAxis columns_, rows_;
    ReconstructionParams params_;
    // Direct lookups per pixel (left, right), and half-resolution tables for interpolation at
    // scattered positions (right, projector).
    RayTable leftRays_, rightRays_, rightRaysInterp_, projectorRays_;
    Pair leftToProjector_, leftToRight_, rightToProjector_;
    geometry::RigidTransform rightToLeft_;

    // The hash: one slot per code cell (dense: a perfect hash of the code word), and per half the
    // cells the last scan touched, so that the next one clears only those.
    std::vector<CellMoments> moments_;
    std::vector<CellMap> maps_;
    std::vector<int> touched_[2];
    // Per band of left rows: the cells its pixels have (non-zero), and per cell the left pixel
    // whose stereo depth checked it and the verdict (0 none yet, 1 agree, 2 disagree).
    struct CellCheck {
        uint16_t x = 0, y = 0;
        uint8_t verdict = 0;
    };
    std::vector<uint8_t> leftSeen_[2];
    std::vector<CellCheck> checks_[2];
    cv::Mat rightDepth_;                 // CV_32F, right-only points
    std::vector<uint8_t> rightRows_;     // rows of rightDepth_ holding points
    cv::Mat leftRemoved_, rightRemoved_; // CV_8U isolated points (read where a depth is)
    Scan scan_;
    ReconstructionStats stats_[2]; // per half
    int kept_[2][2] = {};          // points kept per view and band
};

} // namespace vl::structured_light
