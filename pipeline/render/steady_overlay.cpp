// steady_overlay.cpp - see steady_overlay.h.
#include "pipeline/render/steady_overlay.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>

namespace vl::render {
namespace {
// `n` (a multiple of 8) bytes from `p`, all zero; memcpy: no alignment assumed.
bool allZero(const uint8_t* p, int n) {
    uint64_t any = 0;
    for (int i = 0; i < n; i += 8) {
        uint64_t w = 0;
        std::memcpy(&w, p + i, sizeof w);
        any |= w;
    }
    return any == 0;
}
} // namespace

SteadyOverlay::SteadyOverlay(int frames)
    : frames_(std::clamp(frames, 1, kMaxFrames)) {}

void SteadyOverlay::apply(cv::Mat& frame) {
    if (!enabled() || frame.empty())
        return;
    if (frame.type() != CV_8UC3) { // nothing to vote with; never a wrong pixel
        reset();
        return;
    }
    if (ring_.empty() || ring_.front().size() != frame.size()) {
        ring_.assign(static_cast<size_t>(frames_), cv::Mat());
        for (cv::Mat& m : ring_)
            m.create(frame.size(), CV_8UC3);
        drawnBits_.create(frame.size());
        held_ = 0;
    }
    if (held_ == 0) { // the slots not yet written say nothing (setTo would allocate)
        std::memset(drawnBits_.data, 0, drawnBits_.total()); // create() made it continuous
        newest_ = -1;
    }
    newest_ = (newest_ + 1) % frames_;
    frame.copyTo(ring_[static_cast<size_t>(newest_)]);
    held_ = std::min(held_ + 1, frames_);
    // A majority of `frames_`, the frames not held yet counted as votes for.
    const int majority = frames_ / 2 + 1;
    const int need = std::max(1, majority - (frames_ - held_));
    const auto bit = static_cast<uint8_t>(1U << static_cast<unsigned>(newest_));
    const auto others = static_cast<uint8_t>(~bit);

    for (int y = 0; y < frame.rows; ++y) {
        uint8_t* px = frame.ptr<uint8_t>(y);
        uint8_t* bits = drawnBits_.ptr<uint8_t>(y);
        for (int x = 0; x < frame.cols; ++x, px += 3) {
            // Most of a vein frame is black in every frame of the history: 8 such pixels at once.
            if ((x & 7) == 0 && x + 8 <= frame.cols && allZero(px, 24) && allZero(bits + x, 8)) {
                x += 7;
                px += 21;
                continue;
            }
            const bool drawn = (px[0] | px[1] | px[2]) != 0;
            const auto b = static_cast<uint8_t>((bits[x] & others) | (drawn ? bit : 0U));
            bits[x] = b;
            if (b == 0)
                continue;
            const int votes = std::popcount(b);
            if (drawn) {
                if (votes < need)
                    px[0] = px[1] = px[2] = 0;
                continue;
            }
            if (votes < need)
                continue;
            // Missed by this frame, drawn by most before it: the newest of those frames' colour.
            for (int k = 1; k < held_; ++k) {
                const int slot = (newest_ - k + frames_) % frames_;
                if ((b >> static_cast<unsigned>(slot)) & 1U) {
                    const uint8_t* src = ring_[static_cast<size_t>(slot)].ptr<uint8_t>(y) + 3 * x;
                    px[0] = src[0];
                    px[1] = src[1];
                    px[2] = src[2];
                    break;
                }
            }
        }
    }
}

} // namespace vl::render
