// veins_json.h - OUT/veins.json of shared/spec/capture-format.md: the 3D vein centrelines
// with radius and (when a skin surface was available) depth, and the timings.
//
// Extra keys (allowed by the spec, ignored by its readers): "source", "frame_index",
// per vein "length_mm", timing_ms "rendering" and "total", a "stats" object, and
// "unmeasured_veins": what the left view saw and the right view supported but no stereo match
// measured (stereo::VeinFrame::unmeasured), as the veins but without "depth_mm": their points
// lie at the frame's vein depth along the left camera's rays, so where they are on the skin is
// known and their depth is not.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "pipeline/base/expected.h"
#include "pipeline/stereo/vein_set.h"

namespace vl::io {

struct VeinsJsonTiming {
    double segmentationMs = 0; // both views
    double matchingMs = 0;
    double reconstructionMs = 0; // triangulation, fitting, depth
    double renderingMs = -1;     // < 0: not written
};

struct VeinsJsonExtras {
    int frameIndex = -1;                         // < 0: not written
    std::map<std::string, double> stats;         // written as "stats": {...} when not empty
    const stereo::VeinSet* unmeasured = nullptr; // "unmeasured_veins" when given
};

std::string formatVeinsJson(const stereo::VeinSet& veins, const VeinsJsonTiming& timing,
                            const VeinsJsonExtras& extras = {});

// Reads the spec's keys back (points, radius_mm, depth_mm); tangents are rebuilt from the
// points. Errors name the file and the key.
struct VeinsJsonFile {
    stereo::VeinSet veins;
    VeinsJsonTiming timing;
};
Expected<VeinsJsonFile> parseVeinsJson(const std::string& text, const std::string& where);
Expected<VeinsJsonFile> readVeinsJson(const std::filesystem::path& path);

} // namespace vl::io
