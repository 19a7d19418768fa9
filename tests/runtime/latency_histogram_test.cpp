#include <cmath>

#include <gtest/gtest.h>

#include "daemon/service/latency_histogram.h"

namespace vl::service {
namespace {

TEST(LatencyHistogram, PercentilesWithinBucketWidth) {
    LatencyHistogram h;
    const auto before = h.snapshot();
    for (int i = 1; i <= 1000; ++i)
        h.record(i * 10.0); // 10 us .. 10 ms uniformly
    const auto now = h.snapshot();
    EXPECT_EQ(LatencyHistogram::count(now, before), 1000u);
    EXPECT_NEAR(LatencyHistogram::percentile(now, before, 0.5), 5000.0, 5000.0 * 0.05);
    EXPECT_NEAR(LatencyHistogram::percentile(now, before, 0.99), 9900.0, 9900.0 * 0.05);
}

TEST(LatencyHistogram, IntervalsAreSeparate) {
    LatencyHistogram h;
    for (int i = 0; i < 100; ++i)
        h.record(1000.0);
    const auto mid = h.snapshot();
    for (int i = 0; i < 100; ++i)
        h.record(50'000.0);
    const auto end = h.snapshot();
    EXPECT_NEAR(LatencyHistogram::percentile(end, mid, 0.5), 50'000.0, 2500.0);
    EXPECT_TRUE(std::isnan(LatencyHistogram::percentile(mid, mid, 0.5)));
}

} // namespace
} // namespace vl::service
