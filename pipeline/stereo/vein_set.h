// vein_set.h - the reconstructed veins of one stereo frame: 3D centrelines with radius and
// depth, what veins.json holds and what the projector renderer draws.
//
// Flat storage (all samples of all veins in one vector, each vein a range of it), so that a
// frame refills the same vectors without allocating.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

namespace vl::stereo {

struct VeinSample {
    cv::Vec3f position;                                      // left camera frame, mm
    cv::Vec3f tangent;                                       // unit, towards the next sample
    float radiusMm = 0.f;                                    // vein radius
    float depthMm = std::numeric_limits<float>::quiet_NaN(); // centreline below the skin along
                                                             // its normal; NaN = no skin model
};

struct VeinCurve {
    uint32_t first = 0; // into VeinSet::samples
    uint32_t count = 0;
    int32_t leftBranch = -1;  // the left centreline branch it was matched from
    int32_t rightBranch = -1; // the right branch most of it was matched to
    float lengthMm = 0.f;
};

struct VeinSet {
    std::vector<VeinCurve> veins;
    std::vector<VeinSample> samples;
    bool hasDepth = false; // depthMm holds values (a skin model was available)

    [[nodiscard]] std::span<const VeinSample> samplesOf(const VeinCurve& v) const {
        return {samples.data() + v.first, v.count};
    }
    [[nodiscard]] double totalLengthMm() const {
        double l = 0;
        for (const auto& v : veins)
            l += v.lengthMm;
        return l;
    }
    void clear() {
        veins.clear();
        samples.clear();
        hasDepth = false;
    }
};

} // namespace vl::stereo
