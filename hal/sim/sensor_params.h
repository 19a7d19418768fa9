// sensor_params.h - the camera sensor and optics of one simulated camera.
//
// Signal chain: scene radiance (relative units; skin under the LED ring is about 0.5) times
// exposure time times analogue gain times `dnPerUnit` gives the mean signal in DN. Electrons =
// DN / gain * electronsPerDn; shot noise is Poisson in electrons, read noise Gaussian; rows get
// a small common offset (row noise); a black level is added; the result is rounded and clipped
// to 8 bits. Fixed patterns: vignetting (radial, relative to the half-diagonal), PRNU (per-pixel
// gain spread), DSNU (per-pixel offset) and a few hot pixels.
#pragma once

#include <cstdint>

namespace vl::sim {

struct SensorParams {
    double dnPerUnit = 14800;   // skin (0.55) at 8 ms and gain 2 is about 130 DN
    double electronsPerDn = 39; // at gain 1: 10 ke- full well over 255 DN
    double readNoiseE = 6;
    double rowNoiseDn = 0.25;
    double blackLevelDn = 2;
    double lensBlurPx = 0.6;  // Gaussian sigma of the lens' point spread
    double vignette2 = -0.25; // relative illumination 1 + v2 r^2 + v4 r^4
    double vignette4 = 0.03;
    double prnu = 0.008; // relative sigma
    double dsnuDn = 0.3;
    int hotPixels = 40;
    uint64_t fixedPatternSeed = 1;
};

} // namespace vl::sim
