// atomic_request.cpp
#include "hal/drm/atomic_request.h"

#include <cerrno>

#include <xf86drm.h>

namespace vl::hal {

bool AtomicRequest::add(uint32_t object, uint32_t property, uint64_t value) {
    if (props_ == kMaxProps)
        return false;
    if (objects_ == 0 || objectIds_[objects_ - 1] != object) {
        if (objects_ == kMaxObjects)
            return false;
        objectIds_[objects_] = object;
        counts_[objects_] = 0;
        ++objects_;
    }
    propIds_[props_] = property;
    values_[props_] = value;
    ++props_;
    ++counts_[objects_ - 1];
    return true;
}

int AtomicRequest::commit(int fd, uint32_t flags, void* userData) const {
    drm_mode_atomic a{};
    a.flags = flags;
    a.count_objs = static_cast<uint32_t>(objects_);
    a.objs_ptr = reinterpret_cast<uintptr_t>(objectIds_.data());
    a.count_props_ptr = reinterpret_cast<uintptr_t>(counts_.data());
    a.props_ptr = reinterpret_cast<uintptr_t>(propIds_.data());
    a.prop_values_ptr = reinterpret_cast<uintptr_t>(values_.data());
    a.user_data = reinterpret_cast<uintptr_t>(userData);
    return drmIoctl(fd, DRM_IOCTL_MODE_ATOMIC, &a) < 0 ? -errno : 0;
}

} // namespace vl::hal
