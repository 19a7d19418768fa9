// atomic_request.h - an atomic KMS commit built in fixed arrays and sent with one ioctl.
//
// libdrm's drmModeAtomicCommit() copies and sorts the request into freshly malloc()ed arrays
// on every call; a page flip per projector refresh must not allocate, so the few properties a
// flip or a modeset needs are kept here and handed to DRM_IOCTL_MODE_ATOMIC directly.
// Properties must be added object by object (all of one object's, then the next object's).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace vl::hal {

class AtomicRequest {
public:
    void clear() {
        objects_ = 0;
        props_ = 0;
    }
    // False when the request is full (a programming error: the capacities fit a modeset).
    bool add(uint32_t object, uint32_t property, uint64_t value);
    // 0 or -errno. `userData` comes back in the page-flip event.
    int commit(int fd, uint32_t flags, void* userData) const;

private:
    static constexpr size_t kMaxObjects = 8;
    static constexpr size_t kMaxProps = 32;
    std::array<uint32_t, kMaxObjects> objectIds_{};
    std::array<uint32_t, kMaxObjects> counts_{};
    std::array<uint32_t, kMaxProps> propIds_{};
    std::array<uint64_t, kMaxProps> values_{};
    size_t objects_ = 0;
    size_t props_ = 0;
};

} // namespace vl::hal
