// plane_warp.cpp
#include "pipeline/render/plane_warp.h"

#include <algorithm>
#include <array>

#include <opencv2/imgproc.hpp>

#include "pipeline/render/grid_map.h"

namespace vl::render {

Expected<PlaneWarp> buildPlaneWarp(const geometry::Rig& rig, double d, double sourceScale) {
    if (!rig.hasProjector())
        return Error::badInput("the calibration has no projector nodes (proj_K, proj_R, ...)");
    const geometry::CameraModel& proj = *rig.projector;
    const geometry::RigidTransform projToLeft = rig.leftToProjector->inverse();
    const cv::Vec3d centre = projToLeft.t; // projector centre in the left frame
    const cv::Size size = proj.size;

    // The rays of a coarse grid of projector pixels, interpolated to the others (grid_map.h).
    const std::vector<cv::Point2f> pixels = gridPixels(size, kPlaneWarpGridStepPx);
    std::vector<cv::Point2f> rays;
    proj.undistort(pixels, rays);
    cv::Mat coarse(gridSize(size, kPlaneWarpGridStepPx), CV_32FC2);
    for (int j = 0; j < coarse.rows; ++j) {
        auto* row = coarse.ptr<cv::Vec2f>(j);
        for (int i = 0; i < coarse.cols; ++i) {
            const cv::Point2f& n = rays[static_cast<size_t>(j * coarse.cols + i)];
            const cv::Vec3d dir = projToLeft.R * cv::Vec3d(n.x, n.y, 1.0);
            row[i] = {kNoSourcePixel, kNoSourcePixel};
            if (std::abs(dir[2]) < 1e-9)
                continue;
            const double s = (d - centre[2]) / dir[2];
            const cv::Vec3d x = centre + s * dir;
            if (s <= 0 || x[2] <= 0)
                continue;
            const cv::Point2d p = rig.left.project(x);
            row[i] = {static_cast<float>(p.x * sourceScale), static_cast<float>(p.y * sourceScale)};
        }
    }
    PlaneWarp warp;
    warp.projectorSize = size;
    warp.sourceScale = sourceScale;
    interpolateGrid(coarse, kPlaneWarpGridStepPx, size, warp.map1, warp.map2);
    indexWarpTiles(warp, cv::Size(cvRound(rig.left.size.width * sourceScale),
                                  cvRound(rig.left.size.height * sourceScale)));
    return warp;
}

void indexWarpTiles(PlaneWarp& warp, cv::Size sourceSize) {
    CV_Assert(warp.map1.type() == CV_16SC2 && warp.map1.size() == warp.projectorSize);
    const cv::Size size = warp.projectorSize;
    const int tilesX = (size.width + kWarpTilePx - 1) / kWarpTilePx;
    const int tilesY = (size.height + kWarpTilePx - 1) / kWarpTilePx;
    warp.sourceSize = sourceSize;
    warp.tileSources.assign(static_cast<size_t>(tilesX) * static_cast<size_t>(tilesY), {});
    const int w = sourceSize.width, h = sourceSize.height;
    for (int ty = 0; ty < tilesY; ++ty)
        for (int tx = 0; tx < tilesX; ++tx) {
            // map1 holds the integer part of each source position; the bilinear remap reads
            // that pixel and the next one in x and y (outside the source: the zero border).
            int x0 = w, y0 = h, x1 = -1, y1 = -1;
            for (int v = ty * kWarpTilePx; v < std::min(size.height, (ty + 1) * kWarpTilePx); ++v) {
                const auto* m = warp.map1.ptr<cv::Vec2s>(v);
                for (int u = tx * kWarpTilePx; u < std::min(size.width, (tx + 1) * kWarpTilePx);
                     ++u) {
                    const int x = m[u][0], y = m[u][1];
                    if (x + 1 < 0 || y + 1 < 0 || x >= w || y >= h)
                        continue;
                    x0 = std::min(x0, std::max(x, 0));
                    y0 = std::min(y0, std::max(y, 0));
                    x1 = std::max(x1, std::min(x + 1, w - 1));
                    y1 = std::max(y1, std::min(y + 1, h - 1));
                }
            }
            if (x1 >= x0 && y1 >= y0)
                warp.tileSources[static_cast<size_t>(ty * tilesX + tx)] =
                    cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
        }
}

namespace {

constexpr int kBlockPx = 16; // the mask's occupancy is kept per block of this many pixels

// acc |= row, byte-wise. Scalar, this loop was 80 % of the tiled draw's time: it needs -O3
// (render/sources.cmake) and restrict parameters (byte pointers may alias) to vectorise.
void orInto(uint8_t* __restrict acc, const uint8_t* __restrict row, int n) {
    for (int x = 0; x < n; ++x)
        acc[x] |= row[x];
}

// scratch.occupied = the integral image of the blocks of `mask` that hold a non-zero pixel.
void indexMaskBlocks(const cv::Mat& mask, WarpScratch& scratch) {
    const int bw = (mask.cols + kBlockPx - 1) / kBlockPx;
    const int bh = (mask.rows + kBlockPx - 1) / kBlockPx;
    scratch.occupied.create(bh + 1, bw + 1);
    scratch.rowOr.resize(static_cast<size_t>(bw) * kBlockPx);
    std::fill(scratch.occupied.ptr<int>(0), scratch.occupied.ptr<int>(0) + bw + 1, 0);
    uint8_t* any = scratch.rowOr.data();
    for (int by = 0; by < bh; ++by) {
        std::fill(scratch.rowOr.begin(), scratch.rowOr.end(), uint8_t{0});
        for (int y = by * kBlockPx; y < std::min(mask.rows, (by + 1) * kBlockPx); ++y)
            orInto(any, mask.ptr<uint8_t>(y), mask.cols);
        const int* above = scratch.occupied.ptr<int>(by);
        int* row = scratch.occupied.ptr<int>(by + 1);
        row[0] = 0;
        int sum = 0;
        for (int bx = 0; bx < bw; ++bx) {
            uint8_t o = 0;
            for (int k = 0; k < kBlockPx; ++k)
                o |= any[bx * kBlockPx + k];
            sum += o != 0;
            row[bx + 1] = above[bx + 1] + sum;
        }
    }
}

// Whether the source rectangle `r` (inside the mask) overlaps a block that holds a vein.
bool touchesVeins(const cv::Mat1i& occupied, const cv::Rect& r) {
    const int bx0 = r.x / kBlockPx, bx1 = (r.x + r.width - 1) / kBlockPx + 1;
    const int by0 = r.y / kBlockPx, by1 = (r.y + r.height - 1) / kBlockPx + 1;
    return occupied(by1, bx1) - occupied(by0, bx1) - occupied(by1, bx0) + occupied(by0, bx0) > 0;
}

// out(region) = remapped(region) / 255 * colour, per channel, through a table.
void colourise(const cv::Mat& remapped, const std::array<cv::Vec3b, 256>& table,
               const cv::Rect& region, cv::Mat& out) {
    for (int y = region.y; y < region.y + region.height; ++y) {
        const uint8_t* m = remapped.ptr<uint8_t>(y);
        auto* o = out.ptr<cv::Vec3b>(y);
        for (int x = region.x; x < region.x + region.width; ++x)
            o[x] = table[m[x]];
    }
}

} // namespace

void drawWarped(const PlaneWarp& warp, const cv::Mat& mask, const cv::Scalar& colour,
                WarpScratch& scratch, cv::Mat& out) {
    CV_Assert(mask.type() == CV_8UC1);
    scratch.remapped.create(warp.projectorSize, CV_8UC1);
    out.create(warp.projectorSize, CV_8UC3);
    std::array<cv::Vec3b, 256> table;
    for (int a = 0; a < 256; ++a)
        table[static_cast<size_t>(a)] = {
            static_cast<uint8_t>(a * static_cast<int>(colour[0]) / 255),
            static_cast<uint8_t>(a * static_cast<int>(colour[1]) / 255),
            static_cast<uint8_t>(a * static_cast<int>(colour[2]) / 255)};
    const cv::Rect frame(cv::Point(0, 0), warp.projectorSize);
    if (warp.tileSources.empty() || mask.size() != warp.sourceSize) {
        cv::remap(mask, scratch.remapped, warp.map1, warp.map2, cv::INTER_LINEAR,
                  cv::BORDER_CONSTANT, 0);
        colourise(scratch.remapped, table, frame, out);
        return;
    }
    indexMaskBlocks(mask, scratch);
    out.setTo(cv::Scalar::all(0));
    const int tilesX = (warp.projectorSize.width + kWarpTilePx - 1) / kWarpTilePx;
    for (size_t t = 0; t < warp.tileSources.size(); ++t) {
        const cv::Rect& source = warp.tileSources[t];
        if (source.empty() || !touchesVeins(scratch.occupied, source))
            continue; // reads only zeros: stays black
        const int tx = static_cast<int>(t) % tilesX, ty = static_cast<int>(t) / tilesX;
        const cv::Rect tile =
            cv::Rect(tx * kWarpTilePx, ty * kWarpTilePx, kWarpTilePx, kWarpTilePx) & frame;
        cv::Mat remapped = scratch.remapped(tile);
        cv::remap(mask, remapped, warp.map1(tile), warp.map2(tile), cv::INTER_LINEAR,
                  cv::BORDER_CONSTANT, 0);
        colourise(scratch.remapped, table, tile, out);
    }
}

} // namespace vl::render
