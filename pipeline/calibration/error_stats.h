// error_stats.h - summary of a set of per-point errors (pixels or millimetres).
#pragma once

#include <span>

namespace vl::calibration {

struct ErrorStats {
    int count = 0;
    double mean = 0.0;
    double rms = 0.0;
    double median = 0.0;
    double max = 0.0;

    static ErrorStats of(std::span<const double> errors);
};

} // namespace vl::calibration
