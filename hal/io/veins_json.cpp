// veins_json.cpp - see veins_json.h.
#include "hal/io/veins_json.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "hal/io/file_bytes.h"

namespace vl::io {

namespace {

using nlohmann::json;

// A tenth of a micrometre: far below the reconstruction's error, and short to print.
double rounded(double v) {
    return std::round(v * 1e4) / 1e4;
}

json veinList(const stereo::VeinSet& veins) {
    json list = json::array();
    int id = 0;
    for (const stereo::VeinCurve& v : veins.veins) {
        json vein;
        vein["id"] = id++;
        json points = json::array(), radius = json::array(), depth = json::array();
        for (const stereo::VeinSample& s : veins.samplesOf(v)) {
            points.push_back(
                {rounded(s.position[0]), rounded(s.position[1]), rounded(s.position[2])});
            radius.push_back(rounded(s.radiusMm));
            // A sample beyond the scanned skin has no depth: null keeps the arrays aligned.
            if (veins.hasDepth)
                depth.push_back(s.depthMm == s.depthMm ? json(rounded(s.depthMm)) : json());
        }
        vein["points"] = std::move(points);
        vein["radius_mm"] = std::move(radius);
        if (veins.hasDepth)
            vein["depth_mm"] = std::move(depth);
        vein["length_mm"] = rounded(v.lengthMm);
        list.push_back(std::move(vein));
    }
    return list;
}

} // namespace

std::string formatVeinsJson(const stereo::VeinSet& veins, const VeinsJsonTiming& timing,
                            const VeinsJsonExtras& extras) {
    json j;
    j["units"] = "mm";
    j["frame"] = "left_camera";
    j["source"] = "veinlight process";
    if (extras.frameIndex >= 0)
        j["frame_index"] = extras.frameIndex;
    j["veins"] = veinList(veins);
    if (extras.unmeasured)
        j["unmeasured_veins"] = veinList(*extras.unmeasured);
    json t;
    t["segmentation"] = rounded(timing.segmentationMs);
    t["matching"] = rounded(timing.matchingMs);
    t["reconstruction"] = rounded(timing.reconstructionMs);
    if (timing.renderingMs >= 0)
        t["rendering"] = rounded(timing.renderingMs);
    t["total"] = rounded(timing.segmentationMs + timing.matchingMs + timing.reconstructionMs +
                         std::max(0.0, timing.renderingMs));
    j["timing_ms"] = std::move(t);
    if (!extras.stats.empty()) {
        json s;
        for (const auto& [key, value] : extras.stats)
            s[key] = rounded(value);
        j["stats"] = std::move(s);
    }
    return j.dump(1) + "\n";
}

Expected<VeinsJsonFile> parseVeinsJson(const std::string& text, const std::string& where) {
    VeinsJsonFile out;
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {
        return Error::badInput(where + ": not JSON: " + e.what());
    }
    if (!j.is_object() || !j.contains("veins") || !j["veins"].is_array())
        return Error::badInput(where + ": no \"veins\" array");
    bool anyDepth = false;
    try {
        for (size_t k = 0; k < j["veins"].size(); ++k) {
            const json& v = j["veins"][k];
            const std::string at = where + ": veins[" + std::to_string(k) + "]";
            if (!v.contains("points") || !v["points"].is_array())
                return Error::badInput(at + ": no \"points\" array");
            const json& pts = v["points"];
            const json* radius = v.contains("radius_mm") ? &v["radius_mm"] : nullptr;
            const json* depth = v.contains("depth_mm") ? &v["depth_mm"] : nullptr;
            if (radius && radius->size() != pts.size())
                return Error::badInput(at + ": radius_mm has " + std::to_string(radius->size()) +
                                       " values for " + std::to_string(pts.size()) + " points");
            if (depth && depth->size() != pts.size())
                return Error::badInput(at + ": depth_mm has " + std::to_string(depth->size()) +
                                       " values for " + std::to_string(pts.size()) + " points");
            stereo::VeinCurve curve;
            curve.first = static_cast<uint32_t>(out.veins.samples.size());
            for (size_t i = 0; i < pts.size(); ++i) {
                const json& p = pts[i];
                if (!p.is_array() || p.size() != 3)
                    return Error::badInput(at + ".points[" + std::to_string(i) +
                                           "]: not [x, y, z]");
                stereo::VeinSample s;
                s.position = {p[0].get<float>(), p[1].get<float>(), p[2].get<float>()};
                if (radius)
                    s.radiusMm = (*radius)[i].get<float>();
                if (depth && !(*depth)[i].is_null()) {
                    s.depthMm = (*depth)[i].get<float>();
                    anyDepth = true;
                }
                out.veins.samples.push_back(s);
            }
            curve.count = static_cast<uint32_t>(pts.size());
            // Tangents and length from the points.
            double length = 0;
            for (uint32_t i = 0; i < curve.count; ++i) {
                auto& s = out.veins.samples[curve.first + i];
                const auto& a = out.veins.samples[curve.first + (i > 0 ? i - 1 : i)].position;
                const auto& b =
                    out.veins.samples[curve.first + (i + 1 < curve.count ? i + 1 : i)].position;
                const cv::Vec3f d = b - a;
                const double n = cv::norm(d);
                s.tangent = n > 0 ? cv::Vec3f(d / static_cast<float>(n)) : cv::Vec3f(1, 0, 0);
                if (i > 0)
                    length +=
                        cv::norm(s.position - out.veins.samples[curve.first + i - 1].position);
            }
            curve.lengthMm = static_cast<float>(length);
            out.veins.veins.push_back(curve);
        }
        if (j.contains("timing_ms") && j["timing_ms"].is_object()) {
            const json& t = j["timing_ms"];
            out.timing.segmentationMs = t.value("segmentation", 0.0);
            out.timing.matchingMs = t.value("matching", 0.0);
            out.timing.reconstructionMs = t.value("reconstruction", 0.0);
            out.timing.renderingMs = t.value("rendering", -1.0);
        }
    } catch (const json::exception& e) {
        return Error::badInput(where + ": " + e.what());
    }
    out.veins.hasDepth = anyDepth;
    return out;
}

Expected<VeinsJsonFile> readVeinsJson(const std::filesystem::path& path) {
    // A frame's veins take tens of KiB.
    auto text = readFileBytes(path, uintmax_t{256} << 20U);
    if (!text)
        return text.error();
    return parseVeinsJson(*text, path.string());
}

} // namespace vl::io
