// truth_files.cpp
#include "hal/sim/truth_files.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace vl::sim {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

Expected<json> readJson(const fs::path& path) {
    std::ifstream in(path);
    if (!in)
        return Error::badInput(path.string() + ": cannot open");
    std::stringstream text;
    text << in.rdbuf();
    json j = json::parse(text.str(), nullptr, false);
    if (j.is_discarded())
        return Error::badInput(path.string() + ": not valid JSON");
    return j;
}

} // namespace

std::string formatVeinsJson(const std::vector<TrueVein>& veins, double visibilityFloor) {
    json out;
    out["units"] = "mm";
    out["frame"] = "left_camera";
    out["source"] = "veinlight simulator ground truth";
    out["visibility_floor"] = visibilityFloor;
    json list = json::array();
    for (const TrueVein& v : veins) {
        json jv;
        jv["id"] = v.id;
        jv["parent"] = v.parent;
        jv["parent_index"] = v.parentIndex;
        json pts = json::array();
        for (const cv::Vec3d& p : v.points)
            pts.push_back({p[0], p[1], p[2]});
        jv["points"] = pts;
        jv["radius_mm"] = v.radiusMm;
        jv["depth_mm"] = v.depthMm;
        jv["contrast"] = v.contrast;
        list.push_back(jv);
    }
    out["veins"] = list;
    out["timing_ms"] = {{"segmentation", 0.0}, {"matching", 0.0}, {"reconstruction", 0.0}};
    return out.dump(1) + "\n";
}

Expected<std::vector<TrueVein>> readVeinsJson(const fs::path& path) {
    auto j = readJson(path);
    if (!j)
        return j.error();
    const std::string file = path.string();
    if (!j->contains("veins") || !(*j)["veins"].is_array())
        return Error::badInput(file + ": no 'veins' array");
    std::vector<TrueVein> veins;
    try {
        for (const json& jv : (*j)["veins"]) {
            TrueVein v;
            v.id = jv.at("id").get<int>();
            v.parent = jv.value("parent", -1);
            v.parentIndex = jv.value("parent_index", -1);
            for (const json& p : jv.at("points"))
                v.points.emplace_back(p.at(0).get<double>(), p.at(1).get<double>(),
                                      p.at(2).get<double>());
            v.radiusMm = jv.at("radius_mm").get<std::vector<double>>();
            v.depthMm = jv.value("depth_mm", std::vector<double>{});
            v.contrast = jv.value("contrast", std::vector<double>{});
            if (v.radiusMm.size() != v.points.size() ||
                (!v.depthMm.empty() && v.depthMm.size() != v.points.size()))
                return Error::badInput(file + ": vein " + std::to_string(v.id) +
                                       ": radius_mm/depth_mm do not match its points");
            veins.push_back(std::move(v));
        }
    } catch (const json::exception& e) {
        return Error::badInput(file + ": malformed vein: " + e.what());
    }
    return veins;
}

std::string formatCentrelinesJson(const ViewCentrelines& left, const ViewCentrelines& right) {
    auto view = [](const ViewCentrelines& v) {
        json list = json::array();
        for (size_t i = 0; i < v.size(); ++i) {
            json pts = json::array();
            for (const auto& p : v[i])
                pts.push_back(p ? json::array({p->x, p->y}) : json(nullptr));
            list.push_back({{"id", static_cast<int>(i)}, {"points", pts}});
        }
        return list;
    };
    json out;
    out["units"] = "px";
    out["note"] = "points[k] is the projection of veins.json point k, null where not visible";
    out["left"] = view(left);
    out["right"] = view(right);
    return out.dump(1) + "\n";
}

Expected<std::array<ViewCentrelines, 2>> readCentrelinesJson(const fs::path& path) {
    auto j = readJson(path);
    if (!j)
        return j.error();
    std::array<ViewCentrelines, 2> out;
    try {
        for (int k = 0; k < 2; ++k) {
            for (const json& jv : j->at(k == 0 ? "left" : "right")) {
                Centreline2d c;
                for (const json& p : jv.at("points"))
                    c.push_back(p.is_null() ? std::nullopt
                                            : std::optional<cv::Point2d>(cv::Point2d(
                                                  p.at(0).get<double>(), p.at(1).get<double>())));
                out[static_cast<size_t>(k)].push_back(std::move(c));
            }
        }
    } catch (const json::exception& e) {
        return Error::badInput(path.string() + ": malformed centrelines: " + e.what());
    }
    return out;
}

std::string formatPly(const std::vector<cv::Vec3f>& points, const std::vector<cv::Vec3f>& normals) {
    std::string header = "ply\nformat binary_little_endian 1.0\ncomment veinlight simulator: true "
                         "skin surface, mm, left camera frame\nelement vertex " +
                         std::to_string(points.size()) +
                         "\nproperty float x\nproperty float y\nproperty float z\n"
                         "property float nx\nproperty float ny\nproperty float nz\nend_header\n";
    std::string out = header;
    out.resize(header.size() + points.size() * 24);
    char* p = out.data() + header.size();
    for (size_t i = 0; i < points.size(); ++i) {
        // x86 and aarch64 Linux are little-endian, as the format says.
        std::memcpy(p, &points[i][0], 12);
        std::memcpy(p + 12, &normals[i][0], 12);
        p += 24;
    }
    return out;
}

json transformToJson(const geometry::RigidTransform& t) {
    json j;
    j["R"] = std::vector<double>(t.R.val, t.R.val + 9);
    j["T"] = {t.t[0], t.t[1], t.t[2]};
    return j;
}

std::optional<geometry::RigidTransform> transformFromJson(const json& j) {
    try {
        const auto r = j.at("R").get<std::vector<double>>();
        const auto t = j.at("T").get<std::vector<double>>();
        if (r.size() != 9 || t.size() != 3)
            return std::nullopt;
        geometry::RigidTransform out;
        std::copy(r.begin(), r.end(), out.R.val);
        out.t = {t[0], t[1], t[2]};
        return out;
    } catch (const json::exception&) {
        return std::nullopt;
    }
}

} // namespace vl::sim
