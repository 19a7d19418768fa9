// gradient_noise.h - smooth deterministic 2D noise (Perlin-style gradient noise) for the slow
// and fine variations of skin albedo, cloth texture and surface ripples.
#pragma once

#include <cstdint>

namespace vl::sim {

class GradientNoise {
public:
    explicit GradientNoise(uint64_t seed = 0)
        : seed_(seed) {}

    // Noise with unit feature size: zero mean, roughly in [-1, 1], C2-smooth.
    [[nodiscard]] double at(double x, double y) const;
    // Sum of `octaves` layers, each at twice the frequency and `gain` times the amplitude,
    // normalised so that the result stays roughly in [-1, 1].
    [[nodiscard]] double fbm(double x, double y, int octaves, double gain = 0.5) const;

private:
    [[nodiscard]] double gradientDot(int64_t ix, int64_t iy, double dx, double dy) const;
    uint64_t seed_;
};

} // namespace vl::sim
