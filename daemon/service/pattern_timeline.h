// pattern_timeline.h - when each scan image (or lit overlay) was on the projector, for
// free-running cameras.
//
// Triggered cameras carry the pattern in their trigger tag. Free-running ones do not, so the
// output thread records here the interval each scan step was on screen, and the worker looks
// a frame's exposure window up: a frame belongs to step s only if its whole exposure lies
// inside step s's interval. A second timeline records the refreshes that showed the overlay:
// a NIR frame whose exposure overlaps one saw the projector's light and is not used (the
// safety net behind the exposure prediction, which a late thread can miss).
// One writer (the output thread), one reader (the worker); each
// entry is guarded by a sequence counter (odd = being written) so a reader never sees a torn
// entry, and nothing allocates.
//
// Memory orders, without standalone fences (ThreadSanitizer cannot model them): the writer
// makes the counter odd, then stores each field with release; the reader loads the counter
// (acquire), each field with acquire, and the counter again. A field value from a write in
// progress is a release store sequenced after the odd increment, so once the reader has
// acquired it the second counter load sees at least that increment and the read is retried;
// fields all from before the write are a consistent entry. On x86 and AArch64 these are plain
// (or ld/stlr) loads and stores.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>

#include "hal/core/trigger_tag.h"

namespace vl::service {

class PatternTimeline {
public:
    struct Match {
        hal::TriggerTag::Kind kind;
        uint16_t pattern;
        uint16_t scan;
    };

    // Output thread: step `kind/pattern` of scan `scan` went on screen at `startNs`; the
    // previous step (if any) ended then.
    void begin(uint16_t scan, hal::TriggerTag::Kind kind, uint16_t pattern, int64_t startNs) {
        if (count_ > 0)
            setEnd(count_ - 1, startNs);
        Entry& e = entries_[count_ % kSize];
        e.seq.fetch_add(1, std::memory_order_relaxed); // odd: writing
        e.scan.store(scan, std::memory_order_release);
        e.kind.store(static_cast<uint8_t>(kind), std::memory_order_release);
        e.pattern.store(pattern, std::memory_order_release);
        e.start.store(startNs, std::memory_order_release);
        e.end.store(INT64_MAX, std::memory_order_release);
        e.seq.fetch_add(1, std::memory_order_release); // even: published
        ++count_;
    }
    // Output thread: the last step left the screen at `endNs`.
    void end(int64_t endNs) {
        if (count_ > 0)
            setEnd(count_ - 1, endNs);
    }

    // Worker: whether any recorded interval overlaps [t0, t1).
    [[nodiscard]] bool overlaps(int64_t t0, int64_t t1) const {
        for (const Entry& e : entries_) {
            for (int attempt = 0; attempt < 3; ++attempt) {
                const uint32_t s0 = e.seq.load(std::memory_order_acquire);
                if (s0 == 0 || (s0 & 1u))
                    break;
                const int64_t start = e.start.load(std::memory_order_acquire);
                const int64_t end = e.end.load(std::memory_order_acquire);
                if (e.seq.load(std::memory_order_relaxed) != s0)
                    continue;
                if (start < t1 && end > t0)
                    return true;
                break;
            }
        }
        return false;
    }

    // Worker: the step whose on-screen interval contains [t0, t1], if any.
    [[nodiscard]] std::optional<Match> lookup(int64_t t0, int64_t t1) const {
        for (const Entry& e : entries_) {
            for (int attempt = 0; attempt < 3; ++attempt) {
                const uint32_t s0 = e.seq.load(std::memory_order_acquire);
                if (s0 == 0 || (s0 & 1u))
                    break;
                const int64_t start = e.start.load(std::memory_order_acquire);
                const int64_t end = e.end.load(std::memory_order_acquire);
                const Match m{
                    static_cast<hal::TriggerTag::Kind>(e.kind.load(std::memory_order_acquire)),
                    e.pattern.load(std::memory_order_acquire),
                    e.scan.load(std::memory_order_acquire)};
                if (e.seq.load(std::memory_order_relaxed) != s0)
                    continue; // rewritten meanwhile: read again
                if (t0 >= start && t1 <= end)
                    return m;
                break;
            }
        }
        return std::nullopt;
    }

private:
    static constexpr size_t kSize = 128; // more than one scan's steps
    struct Entry {
        std::atomic<uint32_t> seq{0};
        std::atomic<uint16_t> scan{0};
        std::atomic<uint8_t> kind{0};
        std::atomic<uint16_t> pattern{0};
        std::atomic<int64_t> start{0};
        std::atomic<int64_t> end{0};
    };
    void setEnd(size_t index, int64_t endNs) {
        Entry& e = entries_[index % kSize];
        e.seq.fetch_add(1, std::memory_order_relaxed);
        e.end.store(endNs, std::memory_order_release);
        e.seq.fetch_add(1, std::memory_order_release);
    }
    std::array<Entry, kSize> entries_{};
    size_t count_ = 0; // writer only
};

} // namespace vl::service
