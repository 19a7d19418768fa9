// thinning.h - fast thinning of a binary image to an 8-connected, one-pixel-wide skeleton.
//
// Zhang & Suen's two sub-iteration parallel thinning (CACM 1984), with both deletion rules as
// 256-entry tables of the 8-neighbourhood code, run over a work list of the foreground pixels
// that shrinks as pixels are deleted: the cost is (foreground pixels) x (vessel half-width)
// table look-ups rather than full-image passes (cv::ximgproc::thinning takes 155 ms on a
// 1280x1024 frame here). Zhang-Suen leaves two-pixel-thick staircases on diagonals; a final
// sequential pass deletes the corner pixels that are simple points and not line ends, so that
// every line pixel of the result has exactly two neighbours.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace vl::segmentation {

class Thinning {
public:
    Thinning();
    // Sizes every buffer for frames of this working size, so that later frames of that size
    // allocate nothing whatever their content.
    void reserve(cv::Size workSize);
    // Thins `image` (0/1, CV_8U) in place. Its outermost rows and columns are cleared first
    // (the neighbourhood look-ups need a background frame).
    void thin(cv::Mat1b& image);

private:
    std::vector<int> list_, deletions_;
    uint8_t zs_[2][256];  // Zhang-Suen deletion tables, per sub-iteration
    uint8_t corner_[256]; // staircase cleanup: corner pixel that is a simple point
};

// The 8-neighbourhood code of pixel p of a 0/1 image: bit i is neighbour i in the order
// N, NE, E, SE, S, SW, W, NW. p must not be on the image border.
inline int neighbourCode(const uint8_t* p, size_t step) {
    const uint8_t* up = p - step;
    const uint8_t* dn = p + step;
    return up[0] | (up[1] << 1) | (p[1] << 2) | (dn[1] << 3) | (dn[0] << 4) | (dn[-1] << 5) |
           (p[-1] << 6) | (up[-1] << 7);
}

// Number of 8-connected foreground components among the 8 neighbours of a pixel with this
// code (its removal keeps the local topology when this is 1 and it has a background
// 4-neighbour).
int neighbourComponents(int code);

} // namespace vl::segmentation
