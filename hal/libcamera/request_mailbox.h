// request_mailbox.h - completed requests handed from libcamera's thread to capture().
//
// libcamera signals a completed request on its own thread, where nothing may block or throw;
// the handler only puts the pointer here and wakes the capture thread. The capacity is the
// number of requests (each is in libcamera's hands, here, or being converted, never twice),
// so a put never fails and nothing is allocated. A mutex and a condition variable: a few
// dozen puts a second, one taker.
#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>

namespace libcamera {
class Request;
}

namespace vl::hal {

class RequestMailbox {
public:
    static constexpr size_t kCapacity = 16;

    // From libcamera's thread.
    void put(libcamera::Request* r) {
        {
            std::lock_guard lock(mutex_);
            if (count_ < kCapacity)
                slots_[(first_ + count_++) % kCapacity] = r;
        }
        cv_.notify_one();
    }
    // From any thread: wakes take() with `woken` set.
    void wake() {
        {
            std::lock_guard lock(mutex_);
            woken_ = true;
        }
        cv_.notify_one();
    }

    struct Taken {
        std::array<libcamera::Request*, kCapacity> requests{}; // oldest first
        size_t count = 0;
        bool woken = false;
    };
    // Waits up to `timeout` for at least one request (or a wake) and takes all there are.
    Taken take(std::chrono::milliseconds timeout) {
        Taken t;
        std::unique_lock lock(mutex_);
        cv_.wait_for(lock, timeout, [this] { return count_ > 0 || woken_; });
        t.woken = woken_;
        woken_ = false;
        for (; count_ > 0; --count_) {
            t.requests[t.count++] = slots_[first_];
            first_ = (first_ + 1) % kCapacity;
        }
        return t;
    }
    void clear() {
        std::lock_guard lock(mutex_);
        count_ = 0;
        first_ = 0;
        woken_ = false;
    }

private:
    std::mutex mutex_;
    std::condition_variable cv_;
    std::array<libcamera::Request*, kCapacity> slots_{};
    size_t first_ = 0;
    size_t count_ = 0;
    bool woken_ = false;
};

} // namespace vl::hal
