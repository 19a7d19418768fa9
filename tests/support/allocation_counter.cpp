// allocation_counter.cpp - the replaced global operator new and delete (see the header). Every
// std container and every cv::Mat allocation (its UMatData) goes through them; malloc itself is
// not counted.
#include "tests/support/allocation_counter.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>

// The replacements pair malloc with free by design; GCC cannot see that.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {

std::atomic<uint64_t> g_allocations{0};

void* countedAlloc(std::size_t n) noexcept {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    return std::malloc(n ? n : 1);
}

void* countedAlignedAlloc(std::size_t n, std::align_val_t a) noexcept {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    void* p = nullptr;
    const std::size_t align = std::max(sizeof(void*), static_cast<std::size_t>(a));
    return posix_memalign(&p, align, n ? n : 1) == 0 ? p : nullptr;
}

} // namespace

namespace vl::test {

uint64_t allocationCount() {
    return g_allocations.load(std::memory_order_relaxed);
}

} // namespace vl::test

void* operator new(std::size_t n) {
    if (void* p = countedAlloc(n))
        return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
    return operator new(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
    return countedAlloc(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
    return countedAlloc(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
    if (void* p = countedAlignedAlloc(n, a))
        return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
    return operator new(n, a);
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete[](void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
    std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
    std::free(p);
}
