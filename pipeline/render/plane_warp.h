// plane_warp.h - the left camera's view mapped to the projector through a plane at the working
// distance: the 2D overlay mode, which stays as the fallback when stereo fails.
//
// For each projector pixel the ray from the projector is cut with the plane z = d of the left
// camera frame and the point projected into the left camera (both through their distortion):
// exactly at every kPlaneWarpGridStepPx-th pixel, bilinearly between (grid_map.h).
// The result is a remap table (projector pixel -> left pixel) built once per calibration;
// each frame is then a remap of the vein mask - of the tiles of the projector frame whose
// source holds some of it (veins cover a few percent of a frame; a whole-frame remap cost
// 4-11 ms of the 2D fallback's frame on the build machine).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"

namespace vl::render {

struct PlaneWarp {
    cv::Mat map1, map2; // for cv::remap, projector size, into left-camera pixels / sourceScale
    cv::Size projectorSize;
    double sourceScale = 1.0; // the source image is the left view scaled by this
    // The source pixels that each kWarpTilePx square of the projector frame reads (row-major
    // tiles, the last ones clipped to the frame), clipped to a source of `sourceSize`; an empty
    // rectangle reads nothing inside it. Filled by indexWarpTiles(); without it, or for a mask
    // of another size, drawWarped() remaps the whole frame.
    std::vector<cv::Rect> tileSources;
    cv::Size sourceSize;
};

inline constexpr int kWarpTilePx = 32;
// The plane's rays are cut at every this many projector pixels and interpolated between.
inline constexpr int kPlaneWarpGridStepPx = 8;

// `sourceScale` lets the warp read a downscaled left image (0.5 = half resolution).
Expected<PlaneWarp> buildPlaneWarp(const geometry::Rig& rig, double workingDistanceMm,
                                   double sourceScale = 1.0);

// Fills warp.tileSources for masks of `sourceSize` from the warp's maps.
void indexWarpTiles(PlaneWarp& warp, cv::Size sourceSize);

// What drawWarped() keeps between calls (sized on the first; nothing allocated after).
struct WarpScratch {
    cv::Mat remapped;           // CV_8UC1, projector size
    cv::Mat1i occupied;         // integral image of the mask's 16 px blocks that hold a vein
    std::vector<uint8_t> rowOr; // one source row: the OR of a block row's rows
};

// Draws `mask` (CV_8UC1 in the warp's source resolution, 255 = vein) into the projector frame
// `out` (CV_8UC3, projector size) in `colour`, black elsewhere; anti-aliased by the bilinear
// remap. The same pixels as a remap of the whole frame, whichever tiles are skipped.
void drawWarped(const PlaneWarp& warp, const cv::Mat& mask, const cv::Scalar& colour,
                WarpScratch& scratch, cv::Mat& out);

} // namespace vl::render
