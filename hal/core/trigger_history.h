// trigger_history.h - the last few exposure triggers, for cameras that are triggered by a
// GPIO line the camera backend itself knows nothing about.
//
// A free-running backend (libcamera 0.0.3 has no trigger API; a plain V4L2 sensor whose
// trigger input is wired to gpio.trigger) sees frames, not triggers. The output thread notes
// each trigger here (tag and time); the capture thread labels a frame with the newest trigger
// that came before the frame's exposure start, which is the trigger that started it when the
// sensor really is wired to the line. Fixed size, so noting and looking up never allocate;
// a mutex is enough (a trigger every other refresh, a lookup per frame, no contention).
#pragma once

#include <array>
#include <cstdint>
#include <mutex>

namespace vl::hal {

class TriggerHistory {
public:
    // From the output thread.
    void note(uint64_t tag, int64_t timeNs) {
        std::lock_guard lock(mutex_);
        entries_[next_] = {tag, timeNs};
        next_ = (next_ + 1) % entries_.size();
        if (count_ < entries_.size())
            ++count_;
    }

    // The tag of the newest trigger at or before `timestampNs`, 0 when there is none (a frame
    // older than every remembered trigger, or no trigger yet).
    [[nodiscard]] uint64_t tagFor(int64_t timestampNs) const {
        std::lock_guard lock(mutex_);
        uint64_t best = 0;
        int64_t bestNs = 0;
        for (size_t i = 0; i < count_; ++i) {
            const Entry& e = entries_[i];
            if (e.timeNs <= timestampNs && (best == 0 || e.timeNs > bestNs)) {
                best = e.tag;
                bestNs = e.timeNs;
            }
        }
        return best;
    }

    void clear() {
        std::lock_guard lock(mutex_);
        count_ = 0;
        next_ = 0;
    }

private:
    struct Entry {
        uint64_t tag = 0;
        int64_t timeNs = 0;
    };
    mutable std::mutex mutex_;
    std::array<Entry, 16> entries_{};
    size_t next_ = 0;
    size_t count_ = 0;
};

} // namespace vl::hal
