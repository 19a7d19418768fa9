// illumination.h - the light that falls on the simulated hand during one exposure, besides
// the ambient: the NIR LED ring and whatever the projector showed.
#pragma once

#include <array>
#include <cstddef>

#include <opencv2/core.hpp>

namespace vl::sim {

// One projector frame that was on screen for part of an exposure.
struct ProjectorExposure {
    const cv::Mat* image = nullptr; // CV_8UC3 BGR at projector size (or CV_8UC1); nullptr = dark
    double fraction = 0.0;          // share of the exposure time it was on screen, 0..1
};

struct Illumination {
    double nirLedFraction = 1.0; // share of the exposure with the NIR LEDs on, 0..1
    static constexpr size_t kMaxProjectorFrames = 4;
    std::array<ProjectorExposure, kMaxProjectorFrames> projector{};
    size_t projectorCount = 0; // entries used in `projector`
};

} // namespace vl::sim
