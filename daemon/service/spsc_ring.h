// spsc_ring.h - a single-producer single-consumer lock-free ring of preallocated slots.
//
// The capture threads hand frames to the worker, and the worker hands projector frames to the
// output thread, through these rings. The slots are constructed once (each holds a full image
// buffer) and reused forever, so nothing is allocated per frame. The producer fills a slot in
// place and publishes it; the consumer may look at every published slot (not only the oldest)
// so that it can skip to the newest stereo pair, and releases slots in order.
//
// Wait-free on both sides: one atomic index per side, each written by its owner only. The
// producer keeps a cached copy of the consumer's index and re-reads the shared one only when
// the ring looks full (the consumer, which wants the newest frame, always re-reads). Memory orders:
//  - own index: load relaxed (only this thread writes it);
//  - other side's index: load acquire, pairing with that side's release store, so that the slot
//    contents written before the publish are visible after it;
//  - publish (commit / release): store release, so the slot writes (producer) or reads
//    (consumer) happen-before the other side sees the new index.
// The indices count up without wrapping into the ring (a 64-bit counter does not overflow in
// the life of the device), so full = (write - read == capacity) and empty = (write == read).
#pragma once

#include <atomic>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace vl::service {

// 64 bytes on every core this runs on (x86-64, Cortex-A76/A55); pinned rather than
// std::hardware_destructive_interference_size, which GCC warns about in headers and sets to
// 256 on generic aarch64.
inline constexpr size_t kCacheLine = 64;

template <class T>
class SpscRing {
public:
    // `init(slot)` is called once per slot to preallocate its buffers.
    template <class Init>
    SpscRing(size_t capacity, Init&& init)
        : capacity_(capacity)
        , slots_(std::make_unique<T[]>(capacity)) {
        assert(capacity >= 1);
        for (size_t i = 0; i < capacity_; ++i)
            init(slots_[i]);
    }
    explicit SpscRing(size_t capacity)
        : SpscRing(capacity, [](T&) {}) {}

    SpscRing(const SpscRing&) = delete;
    SpscRing& operator=(const SpscRing&) = delete;

    [[nodiscard]] size_t capacity() const { return capacity_; }

    // --- producer side -------------------------------------------------------------------
    // The slot to fill next, or nullptr when every slot is published and not yet released.
    [[nodiscard]] T* tryAcquire() noexcept {
        const uint64_t w = write_.load(std::memory_order_relaxed);
        if (w - readCache_ == capacity_) {
            readCache_ = read_.load(std::memory_order_acquire);
            if (w - readCache_ == capacity_)
                return nullptr;
        }
        return &slots_[w % capacity_];
    }
    // Publishes the slot returned by the last tryAcquire().
    void commit() noexcept {
        write_.store(write_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
    }

    // --- consumer side -------------------------------------------------------------------
    // Number of published slots the consumer may read now.
    // (The consumer wants the newest frames, so this always reads the producer's index; the
    // snapshot is kept for peek() and release().)
    [[nodiscard]] size_t available() noexcept {
        const uint64_t r = read_.load(std::memory_order_relaxed);
        writeCache_ = write_.load(std::memory_order_acquire);
        return static_cast<size_t>(writeCache_ - r);
    }
    // The k-th oldest published slot, k < available().
    [[nodiscard]] T& peek(size_t k) noexcept {
        const uint64_t r = read_.load(std::memory_order_relaxed);
        assert(r + k < writeCache_);
        return slots_[(r + k) % capacity_];
    }
    // Gives the n oldest slots back to the producer.
    void release(size_t n = 1) noexcept {
        const uint64_t r = read_.load(std::memory_order_relaxed);
        assert(r + n <= writeCache_);
        read_.store(r + n, std::memory_order_release);
    }

private:
    const size_t capacity_;
    std::unique_ptr<T[]> slots_;

    alignas(kCacheLine) std::atomic<uint64_t> write_{0}; // written by the producer
    alignas(kCacheLine) uint64_t readCache_ = 0;         // producer's copy of read_
    alignas(kCacheLine) std::atomic<uint64_t> read_{0};  // written by the consumer
    alignas(kCacheLine) uint64_t writeCache_ = 0;        // consumer's copy of write_
};

} // namespace vl::service
