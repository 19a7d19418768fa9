// tube_mesh.h - vein surfaces as tubes around the 3D centrelines (IAS paper: "vein surfaces
// are obtained by generating cylindrical rings along the tangent direction of the 3D vein
// centerlines"): OUT/veins_mesh.ply. Offline (the CLI), not per frame.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/stereo/vein_set.h"

namespace vl::stereo {

struct TubeMesh {
    std::vector<cv::Vec3f> vertices;            // left camera frame, mm
    std::vector<cv::Vec3f> normals;             // unit, outwards
    std::vector<cv::Vec3b> colours;             // BGR per vertex (e.g. the depth colour)
    std::vector<std::array<uint32_t, 3>> faces; // counter-clockwise seen from outside
};

struct TubeMeshParams {
    int sides = 12;    // vertices per ring
    int ringEvery = 2; // a ring at every n-th centreline sample (and at the ends)
    bool caps = true;  // close the ends
};

// `colourOf(sample)` gives each ring's colour (BGR).
template <class ColourOf>
TubeMesh buildTubeMesh(const VeinSet& veins, const TubeMeshParams& params, ColourOf colourOf);

// The untemplated core: one colour per sample (veins.samples order).
TubeMesh buildTubeMesh(const VeinSet& veins, const TubeMeshParams& params,
                       const std::vector<cv::Vec3b>& sampleColours);

template <class ColourOf>
TubeMesh buildTubeMesh(const VeinSet& veins, const TubeMeshParams& params, ColourOf colourOf) {
    std::vector<cv::Vec3b> colours;
    colours.reserve(veins.samples.size());
    for (const VeinSample& s : veins.samples)
        colours.push_back(colourOf(s));
    return buildTubeMesh(veins, params, colours);
}

} // namespace vl::stereo
