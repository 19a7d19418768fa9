// grid_map.h - a projector -> camera pixel map computed at the nodes of a coarse grid of
// projector pixels and interpolated bilinearly to every pixel.
//
// The warps' maps are smooth functions of the projector pixel (a plane or the skin, seen through
// two lenses' distortion), so over 8 px a bilinear interpolation stays far below the maps' own
// 1/32 px fixed point (every pixel of the plane warp within 0.023 px of its own ray's point:
// `PlaneWarpGrid.EveryPixelReadsWhereItsOwnRayMeetsThePlane`) at a small part of the cost: the
// plane warp computed ray by ray for all 0.9 M projector pixels took 175 ms of every skin scan's
// processing on the build machine.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace vl::render {

// A node the map has no value for (its ray misses everything); pixels next to it get it too.
inline constexpr float kNoSourcePixel = -1e6f;

// The nodes covering `size`: node (i, j) sits on pixel (i * step, j * step), the last ones on or
// past the last pixel.
cv::Size gridSize(cv::Size size, int step);

// The pixel of every node of gridSize(size, step), row-major.
std::vector<cv::Point2f> gridPixels(cv::Size size, int step);

// `coarse` (CV_32FC2, gridSize(size, step)) interpolated to every pixel of `size`, written as
// cv::remap's fixed-point maps (map1 CV_16SC2, map2 CV_16UC1, what cv::convertMaps makes of a
// float map: the float map of 7 MB is never made). A pixel whose interpolation would read a
// kNoSourcePixel node has no source either.
void interpolateGrid(const cv::Mat& coarse, int step, cv::Size size, cv::Mat& map1, cv::Mat& map2);

} // namespace vl::render
