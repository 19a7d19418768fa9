// dumb_buffer.h - one CPU-drawn scan-out buffer: a KMS dumb buffer (XRGB8888), its
// framebuffer object and its mapping, created once and destroyed together.
#pragma once

#include <cstdint>
#include <memory>

#include <opencv2/core.hpp>

#include "hal/core/memory_map.h"
#include "pipeline/base/expected.h"

namespace vl::hal {

class DumbBuffer {
public:
    // Creates a width x height XRGB8888 buffer on the card `fd`, cleared to black.
    static Expected<std::unique_ptr<DumbBuffer>> create(int fd, int width, int height);
    ~DumbBuffer();
    DumbBuffer(const DumbBuffer&) = delete;
    DumbBuffer& operator=(const DumbBuffer&) = delete;

    [[nodiscard]] uint32_t framebuffer() const { return fb_; }
    // The pixels as a BGRA image over the mapping (XRGB8888 is B, G, R, X in memory).
    [[nodiscard]] cv::Mat& pixels() { return pixels_; }

    DumbBuffer(int fd, uint32_t handle, uint32_t pitch, uint64_t size);

private:
    int fd_;
    uint32_t handle_;
    uint32_t pitch_;
    uint64_t size_;
    uint32_t fb_ = 0;
    MemoryMap map_;
    cv::Mat pixels_;
};

} // namespace vl::hal
