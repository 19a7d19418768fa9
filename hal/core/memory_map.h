// memory_map.h - one mmap()ed region, unmapped when its owner goes.
//
// Camera buffers (V4L2 MMAP buffers, libcamera's dmabufs) and the projector's dumb buffers are
// mapped once at start-up and reused for every frame; this is the owner of each mapping.
#pragma once

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <sys/mman.h>
#include <utility>

#include "pipeline/base/expected.h"

namespace vl::hal {

class MemoryMap {
public:
    MemoryMap() = default;
    ~MemoryMap() { reset(); }
    MemoryMap(MemoryMap&& other) noexcept
        : data_(std::exchange(other.data_, nullptr))
        , length_(std::exchange(other.length_, 0)) {}
    MemoryMap& operator=(MemoryMap&& other) noexcept {
        if (this != &other) {
            reset();
            data_ = std::exchange(other.data_, nullptr);
            length_ = std::exchange(other.length_, 0);
        }
        return *this;
    }
    MemoryMap(const MemoryMap&) = delete;
    MemoryMap& operator=(const MemoryMap&) = delete;

    // Maps `length` bytes of `fd` from `offset` (page aligned). `what` names the buffer in the
    // error ("/dev/video0 buffer 2").
    static Expected<MemoryMap> map(int fd, size_t length, int64_t offset, int prot,
                                   const std::string& what) {
        void* p = ::mmap(nullptr, length, prot, MAP_SHARED, fd, static_cast<off_t>(offset));
        if (p == MAP_FAILED)
            return Error::failed(what + ": mmap of " + std::to_string(length) +
                                 " bytes failed: " + std::strerror(errno));
        MemoryMap m;
        m.data_ = static_cast<uint8_t*>(p);
        m.length_ = length;
        return m;
    }

    [[nodiscard]] uint8_t* data() const { return data_; }
    [[nodiscard]] size_t length() const { return length_; }
    [[nodiscard]] bool valid() const { return data_ != nullptr; }

    void reset() {
        if (data_)
            ::munmap(data_, length_);
        data_ = nullptr;
        length_ = 0;
    }

private:
    uint8_t* data_ = nullptr;
    size_t length_ = 0;
};

} // namespace vl::hal
