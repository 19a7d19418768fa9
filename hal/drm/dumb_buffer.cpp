// dumb_buffer.cpp
#include "hal/drm/dumb_buffer.h"

#include <cerrno>
#include <cstring>

#include <drm_fourcc.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

namespace vl::hal {

Expected<std::unique_ptr<DumbBuffer>> DumbBuffer::create(int fd, int width, int height) {
    drm_mode_create_dumb create{};
    create.width = static_cast<uint32_t>(width);
    create.height = static_cast<uint32_t>(height);
    create.bpp = 32;
    if (drmIoctl(fd, DRM_IOCTL_MODE_CREATE_DUMB, &create) < 0)
        return Error::failed("cannot create a " + std::to_string(width) + "x" +
                             std::to_string(height) + " dumb buffer: " + std::strerror(errno));
    // From here the destructor releases what has been made.
    auto b = std::make_unique<DumbBuffer>(fd, create.handle, create.pitch, create.size);
    const uint32_t handles[4] = {create.handle, 0, 0, 0};
    const uint32_t pitches[4] = {create.pitch, 0, 0, 0};
    const uint32_t offsets[4] = {0, 0, 0, 0};
    if (drmModeAddFB2(fd, create.width, create.height, DRM_FORMAT_XRGB8888, handles, pitches,
                      offsets, &b->fb_, 0) < 0)
        return Error::failed(std::string("drmModeAddFB2 (XRGB8888): ") + std::strerror(errno));
    drm_mode_map_dumb map{};
    map.handle = create.handle;
    if (drmIoctl(fd, DRM_IOCTL_MODE_MAP_DUMB, &map) < 0)
        return Error::failed(std::string("DRM_IOCTL_MODE_MAP_DUMB: ") + std::strerror(errno));
    auto m = MemoryMap::map(fd, create.size, static_cast<int64_t>(map.offset),
                            PROT_READ | PROT_WRITE, "dumb buffer");
    if (!m)
        return m.error();
    b->map_ = std::move(*m);
    b->pixels_ = cv::Mat(height, width, CV_8UC4, b->map_.data(), create.pitch);
    std::memset(b->map_.data(), 0, create.size);
    return b;
}

DumbBuffer::DumbBuffer(int fd, uint32_t handle, uint32_t pitch, uint64_t size)
    : fd_(fd)
    , handle_(handle)
    , pitch_(pitch)
    , size_(size) {}

DumbBuffer::~DumbBuffer() {
    pixels_.release();
    map_.reset();
    if (fb_)
        drmModeRmFB(fd_, fb_);
    drm_mode_destroy_dumb destroy{};
    destroy.handle = handle_;
    drmIoctl(fd_, DRM_IOCTL_MODE_DESTROY_DUMB, &destroy);
}

} // namespace vl::hal
