// truth_graphs.cpp - see truth_graphs.h.
#include "tests/stereo/truth_graphs.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace vl::stereo_test {

segmentation::CenterlineGraph
graphFromTruth(const std::vector<sim::TrueVein>& veins, const sim::ViewCentrelines& view,
               const geometry::CameraModel& camera, const geometry::RigidTransform& worldToCamera,
               const OracleNoise& noise, const std::vector<int>& skipVeins, double spacingPx,
               int minPoints) {
    segmentation::CenterlineGraph g;
    g.imageSize = camera.size;
    std::mt19937_64 rng(noise.seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    for (size_t v = 0; v < veins.size() && v < view.size(); ++v) {
        if (std::find(skipVeins.begin(), skipVeins.end(), veins[v].id) != skipVeins.end())
            continue;
        const auto& pts = view[v];
        size_t k = 0;
        while (k < pts.size()) {
            while (k < pts.size() && !pts[k])
                ++k;
            size_t e = k;
            while (e < pts.size() && pts[e])
                ++e;
            if (static_cast<int>(e - k) >= minPoints) {
                // Resample the stretch every spacingPx (linear between the true samples).
                std::vector<cv::Point2d> p;
                std::vector<double> w;
                for (size_t i = k; i < e; ++i) {
                    p.push_back(*pts[i]);
                    const cv::Vec3d c = worldToCamera.apply(veins[v].points[i]);
                    w.push_back(2.0 * veins[v].radiusMm[i] * camera.fx() / c[2]);
                }
                std::vector<double> arc(p.size(), 0.0);
                for (size_t i = 1; i < p.size(); ++i)
                    arc[i] = arc[i - 1] + cv::norm(p[i] - p[i - 1]);
                segmentation::CenterlineBranch b;
                b.firstPoint = static_cast<uint32_t>(g.points.size());
                const double total = arc[p.size() - 1];
                const int samples = std::max(2, static_cast<int>(total / spacingPx) + 1);
                size_t seg = 0;
                // Smooth noise across the vein: a random walk low-passed over ~10 samples.
                double offset = 0;
                for (int s = 0; s < samples; ++s) {
                    const double at = total * s / (samples - 1);
                    while (seg + 2 < p.size() && arc[seg + 1] < at)
                        ++seg;
                    const double len = arc[seg + 1] - arc[seg];
                    const double t = len > 0 ? (at - arc[seg]) / len : 0;
                    segmentation::CenterlinePoint q;
                    const cv::Point2d pos = p[seg] + t * (p[seg + 1] - p[seg]);
                    const cv::Point2d dir = p[seg + 1] - p[seg];
                    const double dn = cv::norm(dir);
                    const cv::Point2d tan = dn > 0 ? dir * (1.0 / dn) : cv::Point2d(1, 0);
                    offset = 0.9 * offset + 0.436 * noise.positionPx * gauss(rng);
                    const cv::Point2d across(-tan.y, tan.x);
                    q.position = cv::Point2f(pos + offset * across);
                    q.tangent = cv::Point2f(tan);
                    q.width = static_cast<float>((w[seg] + t * (w[seg + 1] - w[seg])) *
                                                 (1.0 + noise.widthFraction * gauss(rng)));
                    q.strength = 1.f;
                    q.contrast = 1.f; // no branch of the truth is faint to the matcher
                    g.points.push_back(q);
                }
                b.pointCount = static_cast<uint32_t>(g.points.size()) - b.firstPoint;
                b.length = static_cast<float>(total);
                double ws = 0;
                for (uint32_t i = 0; i < b.pointCount; ++i)
                    ws += g.points[b.firstPoint + i].width;
                b.meanWidth = static_cast<float>(ws / b.pointCount);
                segmentation::CenterlineNode a, z;
                a.position = g.points[b.firstPoint].position;
                z.position = g.points[b.firstPoint + b.pointCount - 1].position;
                a.degree = z.degree = 1;
                b.startNode = static_cast<int32_t>(g.nodes.size());
                g.nodes.push_back(a);
                b.endNode = static_cast<int32_t>(g.nodes.size());
                g.nodes.push_back(z);
                g.branches.push_back(b);
            }
            k = e;
        }
    }
    return g;
}

} // namespace vl::stereo_test
