// sim_random.h - the simulator's random numbers: the same stream for a seed on every build.
//
// std::normal_distribution and friends are implementation-defined (libstdc++ and libc++ give
// different streams), so a scene drawn with them would change with the standard library. The
// simulator draws everything from xoshiro256** seeded through splitmix64 and turns the bits
// into uniforms and normals itself.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace vl::sim {

// splitmix64 step: a good 64-bit mixer, also used to derive independent seeds.
[[nodiscard]] constexpr uint64_t mix64(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}
// A seed for a named sub-stream ("veins", "hairs", view 1 ...) of a scene seed.
[[nodiscard]] constexpr uint64_t deriveSeed(uint64_t seed, uint64_t stream) {
    return mix64(mix64(seed) ^ mix64(stream * 0xD1B54A32D192ED03ull + 1));
}

class SimRandom {
public:
    explicit SimRandom(uint64_t seed) {
        uint64_t x = seed;
        for (uint64_t& s : s_) {
            x = mix64(x);
            s = x;
        }
    }

    uint64_t next() {
        const uint64_t result = rotl(s_[1] * 5, 7) * 9;
        const uint64_t t = s_[1] << 17;
        s_[2] ^= s_[0];
        s_[3] ^= s_[1];
        s_[1] ^= s_[2];
        s_[0] ^= s_[3];
        s_[2] ^= t;
        s_[3] = rotl(s_[3], 45);
        return result;
    }

    // Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    // Uniform integer in [lo, hi] (inclusive); the tiny modulo bias does not matter here.
    int uniformInt(int lo, int hi) {
        const auto span = static_cast<uint64_t>(hi - lo + 1);
        return lo + static_cast<int>(next() % span);
    }
    bool chance(double p) { return uniform() < p; }
    // Standard normal (Box-Muller; the second value is dropped to keep the stream simple).
    double normal() {
        double u1 = uniform();
        while (u1 <= 0.0)
            u1 = uniform();
        const double u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    }
    double normal(double mean, double sigma) { return mean + sigma * normal(); }
    // A sign, +1 or -1.
    double sign() { return (next() >> 63) != 0 ? 1.0 : -1.0; }

private:
    static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    uint64_t s_[4];
};

} // namespace vl::sim
