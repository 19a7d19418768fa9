// latency_histogram.h - a lock-free histogram of durations for percentiles (p50/p95/p99).
//
// One thread records (the worker or the output thread); the metrics thread reads. Buckets are
// logarithmic, 4 % wide from 1 us to about 30 s, so a percentile is exact to 4 %. Recording is
// one relaxed increment (no allocation, no lock); readers take a snapshot and subtract the
// previous one to get the percentiles of the last interval.
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>

namespace vl::service {

class LatencyHistogram {
public:
    static constexpr int kBuckets = 440; // 1.04^440 us ~ 31 s
    using Counts = std::array<uint32_t, kBuckets>;

    void record(double microseconds) noexcept {
        counts_[static_cast<size_t>(bucketOf(microseconds))].fetch_add(1,
                                                                       std::memory_order_relaxed);
    }

    [[nodiscard]] Counts snapshot() const noexcept {
        Counts c{};
        for (size_t i = 0; i < c.size(); ++i)
            c[i] = counts_[i].load(std::memory_order_relaxed);
        return c;
    }

    // Percentile q (0..1) in microseconds of the counts in (now - before); NaN when empty.
    static double percentile(const Counts& now, const Counts& before, double q) noexcept {
        uint64_t total = 0;
        for (size_t i = 0; i < now.size(); ++i)
            total += now[i] - before[i];
        if (total == 0)
            return std::nan("");
        const uint64_t rank = static_cast<uint64_t>(std::ceil(q * static_cast<double>(total)));
        uint64_t seen = 0;
        for (size_t i = 0; i < now.size(); ++i) {
            seen += now[i] - before[i];
            if (seen >= rank && seen > 0)
                return upperEdge(static_cast<int>(i));
        }
        return upperEdge(kBuckets - 1);
    }
    static uint64_t count(const Counts& now, const Counts& before) noexcept {
        uint64_t total = 0;
        for (size_t i = 0; i < now.size(); ++i)
            total += now[i] - before[i];
        return total;
    }

    static int bucketOf(double us) noexcept {
        if (!(us > 1.0))
            return 0;
        const int b = static_cast<int>(std::log(us) / kLogStep) + 1;
        return b >= kBuckets ? kBuckets - 1 : b;
    }
    // Bucket b holds [1.04^(b-1), 1.04^b) us; its upper edge is the (conservative) value.
    static double upperEdge(int b) noexcept { return std::exp(kLogStep * b); }

private:
    static constexpr double kLogStep = 0.039220713153281; // ln(1.04)
    std::array<std::atomic<uint32_t>, kBuckets> counts_{};
};

} // namespace vl::service
