// error_stats.cpp
#include "pipeline/calibration/error_stats.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace vl::calibration {

ErrorStats ErrorStats::of(std::span<const double> errors) {
    ErrorStats s;
    s.count = static_cast<int>(errors.size());
    if (errors.empty())
        return s;
    double sum = 0.0, sum2 = 0.0;
    for (double e : errors) {
        sum += e;
        sum2 += e * e;
        s.max = std::max(s.max, e);
    }
    s.mean = sum / static_cast<double>(errors.size());
    s.rms = std::sqrt(sum2 / static_cast<double>(errors.size()));
    std::vector<double> sorted(errors.begin(), errors.end());
    const size_t mid = sorted.size() / 2;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(mid), sorted.end());
    s.median = sorted[mid];
    if (sorted.size() % 2 == 0) {
        const double below =
            *std::max_element(sorted.begin(), sorted.begin() + static_cast<long>(mid));
        s.median = 0.5 * (s.median + below);
    }
    return s;
}

} // namespace vl::calibration
