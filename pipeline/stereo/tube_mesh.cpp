// tube_mesh.cpp - see tube_mesh.h.
#include "pipeline/stereo/tube_mesh.h"

#include <algorithm>
#include <cmath>

namespace vl::stereo {

namespace {

cv::Vec3d perpendicular(const cv::Vec3d& t) {
    // Any unit vector across t: start from the axis least aligned with it.
    const cv::Vec3d a = std::abs(t[0]) < 0.6
                            ? cv::Vec3d(1, 0, 0)
                            : (std::abs(t[1]) < 0.6 ? cv::Vec3d(0, 1, 0) : cv::Vec3d(0, 0, 1));
    return cv::normalize(a - t * a.dot(t));
}

} // namespace

TubeMesh buildTubeMesh(const VeinSet& veins, const TubeMeshParams& params,
                       const std::vector<cv::Vec3b>& sampleColours) {
    TubeMesh mesh;
    const int sides = std::max(3, params.sides);
    const int every = std::max(1, params.ringEvery);
    constexpr double kTwoPi = 6.283185307179586;
    for (const VeinCurve& v : veins.veins) {
        if (v.count < 2)
            continue;
        // Ring positions: every n-th sample and the last.
        std::vector<uint32_t> at;
        for (uint32_t k = 0; k < v.count; k += static_cast<uint32_t>(every))
            at.push_back(v.first + k);
        if (at.back() != v.first + v.count - 1)
            at.push_back(v.first + v.count - 1);
        // A rotation-minimising frame (parallel transport): the rings do not twist.
        cv::Vec3d normal = perpendicular(cv::Vec3d(veins.samples[at.front()].tangent));
        const uint32_t base = static_cast<uint32_t>(mesh.vertices.size());
        for (const uint32_t i : at) {
            const VeinSample& s = veins.samples[i];
            const cv::Vec3d t = cv::normalize(cv::Vec3d(s.tangent));
            normal = normal - t * normal.dot(t);
            if (cv::norm(normal) < 1e-9)
                normal = perpendicular(t);
            normal = cv::normalize(normal);
            const cv::Vec3d binormal = t.cross(normal);
            const cv::Vec3b colour =
                i < sampleColours.size() ? sampleColours[i] : cv::Vec3b(255, 255, 255);
            for (int k = 0; k < sides; ++k) {
                const double a = kTwoPi * k / sides;
                const cv::Vec3d dir = std::cos(a) * normal + std::sin(a) * binormal;
                mesh.vertices.emplace_back(cv::Vec3d(s.position) + s.radiusMm * dir);
                mesh.normals.emplace_back(dir);
                mesh.colours.push_back(colour);
            }
        }
        const uint32_t rings = static_cast<uint32_t>(at.size());
        const uint32_t S = static_cast<uint32_t>(sides);
        for (uint32_t r = 0; r + 1 < rings; ++r)
            for (uint32_t k = 0; k < S; ++k) {
                // Ring r at angle k (a), k + 1 (b), ring r + 1 (c, d): the angle turns about
                // the tangent, so a-b-d and a-d-c face outwards.
                const uint32_t a = base + r * S + k, b = base + r * S + (k + 1) % S;
                const uint32_t c = a + S, d = b + S;
                mesh.faces.push_back({a, b, d});
                mesh.faces.push_back({a, d, c});
            }
        if (params.caps) {
            for (const bool end : {false, true}) {
                const uint32_t ring = end ? rings - 1 : 0;
                const VeinSample& s = veins.samples[at[end ? rings - 1 : 0]];
                const uint32_t centre = static_cast<uint32_t>(mesh.vertices.size());
                mesh.vertices.push_back(s.position);
                const cv::Vec3f outward = end ? s.tangent : -s.tangent;
                mesh.normals.push_back(outward);
                mesh.colours.push_back(mesh.colours[base + ring * S]);
                for (uint32_t k = 0; k < S; ++k) {
                    const uint32_t a = base + ring * S + k, b = base + ring * S + (k + 1) % S;
                    if (end)
                        mesh.faces.push_back({centre, a, b});
                    else
                        mesh.faces.push_back({centre, b, a});
                }
            }
        }
    }
    return mesh;
}

} // namespace vl::stereo
