// thinning.cpp - see thinning.h.
#include "pipeline/segmentation/thinning.h"

#include <algorithm>
#include <bit>

namespace vl::segmentation {

namespace {

inline bool bit(int code, int i) {
    return ((code >> i) & 1) != 0;
}

} // namespace

int neighbourComponents(int code) {
    // Ring order N, NE, E, SE, S, SW, W, NW: consecutive ring members touch, and so do two
    // 4-neighbours around a corner (N-E, E-S, S-W, W-N) even when the corner is empty.
    int parent[8];
    for (int i = 0; i < 8; ++i)
        parent[i] = i;
    const auto find = [&](int i) {
        while (parent[i] != i)
            i = parent[i] = parent[parent[i]];
        return i;
    };
    const auto join = [&](int a, int b) {
        if (bit(code, a) && bit(code, b))
            parent[find(a)] = find(b);
    };
    for (int i = 0; i < 8; ++i)
        join(i, (i + 1) % 8);
    for (int i = 0; i < 8; i += 2)
        join(i, (i + 2) % 8);
    int n = 0;
    for (int i = 0; i < 8; ++i)
        if (bit(code, i) && find(i) == i)
            ++n;
    return n;
}

Thinning::Thinning() {
    for (int code = 0; code < 256; ++code) {
        // Zhang-Suen with P2..P9 = N, NE, E, SE, S, SW, W, NW.
        const bool p2 = bit(code, 0), p4 = bit(code, 2), p6 = bit(code, 4), p8 = bit(code, 6);
        const int b = std::popcount(static_cast<unsigned>(code));
        int a = 0; // 0 -> 1 transitions around the ring
        for (int i = 0; i < 8; ++i)
            a += !bit(code, i) && bit(code, (i + 1) % 8);
        const bool common = b >= 2 && b <= 6 && a == 1;
        zs_[0][code] = common && !(p2 && p4 && p6) && !(p4 && p6 && p8);
        zs_[1][code] = common && !(p2 && p4 && p8) && !(p2 && p6 && p8);
        // Corner of a staircase: two perpendicular 4-neighbours, a simple point, not an end.
        const bool corner = (p2 && p4) || (p4 && p6) || (p6 && p8) || (p8 && p2);
        const bool has4Background = !p2 || !p4 || !p6 || !p8;
        corner_[code] = corner && b >= 2 && has4Background && neighbourComponents(code) == 1;
    }
}

void Thinning::reserve(cv::Size s) {
    list_.reserve(static_cast<size_t>(s.area()));
    deletions_.reserve(static_cast<size_t>(s.area()));
}

void Thinning::thin(cv::Mat1b& image) {
    const int w = image.cols;
    const int h = image.rows;
    if (w < 3 || h < 3) {
        for (int y = 0; y < h; ++y)
            std::fill(image.ptr<uint8_t>(y), image.ptr<uint8_t>(y) + w, uint8_t{0});
        return;
    }
    std::fill(image.ptr<uint8_t>(0), image.ptr<uint8_t>(0) + w, uint8_t{0});
    std::fill(image.ptr<uint8_t>(h - 1), image.ptr<uint8_t>(h - 1) + w, uint8_t{0});
    for (int y = 0; y < h; ++y) {
        image(y, 0) = 0;
        image(y, w - 1) = 0;
    }
    const size_t step = image.step[0];
    uint8_t* base = image.data;
    list_.clear();
    for (int y = 1; y < h - 1; ++y) {
        const uint8_t* r = image.ptr<uint8_t>(y);
        for (int x = 1; x < w - 1; ++x)
            if (r[x])
                list_.push_back(static_cast<int>(static_cast<size_t>(y) * step) + x);
    }
    bool changed = true;
    while (changed) {
        changed = false;
        for (int sub = 0; sub < 2; ++sub) {
            deletions_.clear();
            const uint8_t* table = zs_[sub];
            for (int off : list_) {
                const uint8_t* p = base + off;
                if (*p && table[neighbourCode(p, step)])
                    deletions_.push_back(off);
            }
            for (int off : deletions_)
                base[off] = 0;
            changed |= !deletions_.empty();
        }
        // Drop the deleted pixels from the work list.
        size_t k = 0;
        for (int off : list_)
            if (base[off])
                list_[k++] = off;
        list_.resize(k);
    }
    // Staircase cleanup, sequential so that two neighbouring corners are not both removed.
    for (int off : list_) {
        uint8_t* p = base + off;
        if (*p && corner_[neighbourCode(p, step)])
            *p = 0;
    }
}

} // namespace vl::segmentation
