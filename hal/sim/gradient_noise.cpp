// gradient_noise.cpp - lattice gradients from a hash of the cell corner, quintic fade.
#include "hal/sim/gradient_noise.h"

#include <cmath>

#include "hal/sim/sim_random.h"

namespace vl::sim {

namespace {
double fade(double t) {
    return t * t * t * (t * (t * 6 - 15) + 10);
}
} // namespace

double GradientNoise::gradientDot(int64_t ix, int64_t iy, double dx, double dy) const {
    const uint64_t h = mix64(seed_ ^ mix64(static_cast<uint64_t>(ix) * 0x9E3779B97F4A7C15ull ^
                                           static_cast<uint64_t>(iy) * 0xC2B2AE3D27D4EB4Full));
    // 16 gradient directions on the unit circle: enough to hide the lattice.
    static constexpr double kGx[16] = {1.0,     0.9239,  0.7071, 0.3827,  0.0,     -0.3827,
                                       -0.7071, -0.9239, -1.0,   -0.9239, -0.7071, -0.3827,
                                       0.0,     0.3827,  0.7071, 0.9239};
    static constexpr double kGy[16] = {0.0,    0.3827,  0.7071,  0.9239,  1.0,     0.9239,
                                       0.7071, 0.3827,  0.0,     -0.3827, -0.7071, -0.9239,
                                       -1.0,   -0.9239, -0.7071, -0.3827};
    const auto k = static_cast<size_t>(h >> 60);
    return kGx[k] * dx + kGy[k] * dy;
}

double GradientNoise::at(double x, double y) const {
    const double fx = std::floor(x), fy = std::floor(y);
    const auto ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
    const double dx = x - fx, dy = y - fy;
    const double n00 = gradientDot(ix, iy, dx, dy);
    const double n10 = gradientDot(ix + 1, iy, dx - 1, dy);
    const double n01 = gradientDot(ix, iy + 1, dx, dy - 1);
    const double n11 = gradientDot(ix + 1, iy + 1, dx - 1, dy - 1);
    const double u = fade(dx), v = fade(dy);
    const double nx0 = n00 + u * (n10 - n00);
    const double nx1 = n01 + u * (n11 - n01);
    // 2D gradient noise peaks near +-0.7; scale to about +-1.
    return 1.4 * (nx0 + v * (nx1 - nx0));
}

double GradientNoise::fbm(double x, double y, int octaves, double gain) const {
    double sum = 0, amp = 1, norm = 0, f = 1;
    for (int o = 0; o < octaves; ++o) {
        // Offset each octave so that their lattices do not line up at the origin.
        sum += amp * at(x * f + 17.31 * o, y * f - 9.73 * o);
        norm += amp;
        amp *= gain;
        f *= 2.0;
    }
    return sum / norm;
}

} // namespace vl::sim
