// view_maps.cpp - ray casting every pixel into the scene and shading what it meets.
#include "hal/sim/view_maps.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "hal/sim/scene_intersector.h"

namespace vl::sim {

using geometry::RigidTransform;

namespace {

// Deterministic per-pixel standard normal from a hash (fixed patterns).
double hashNormal(uint64_t seed, int x, int y) {
    const uint64_t h1 =
        mix64(seed ^ mix64((static_cast<uint64_t>(y) << 32) ^ static_cast<uint64_t>(x)));
    const uint64_t h2 = mix64(h1);
    const double u1 = (static_cast<double>(h1 >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(h2 >> 11) * 0x1.0p-53;
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}

} // namespace

Viewpoint cameraViewpoint(const Scene& scene, io::View view) {
    Viewpoint v;
    const bool left = view == io::View::Left;
    v.model = left ? scene.rig().left : scene.rig().right;
    v.worldToView = left ? RigidTransform{} : scene.rig().leftToRight;
    v.sensor = left ? 0 : 1;
    return v;
}

Viewpoint projectorViewpoint(const Scene& scene) {
    Viewpoint v;
    v.model = *scene.rig().projector;
    v.worldToView = *scene.rig().leftToProjector;
    v.sensor = -1;
    return v;
}

ViewRays::ViewRays(const geometry::CameraModel& model) {
    const cv::Size size = model.size;
    normalized_.create(size, CV_64FC2);
    const double fx = model.K(0, 0), fy = model.K(1, 1), cx = model.K(0, 2), cy = model.K(1, 2),
                 skew = model.K(0, 1);
    cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            auto* row = normalized_.ptr<cv::Vec2d>(y);
            cv::Point2d x(0, 0);
            for (int px = 0; px < size.width; ++px) {
                const double yd = (y - cy) / fy;
                const double xd = (px - cx - skew * yd) / fx;
                // Fixed-point iteration on the residual from the neighbour's solution: the
                // distortion of a real lens is a small perturbation, so it contracts fast.
                if (px == 0)
                    x = {xd, yd};
                for (int it = 0; it < 50; ++it) {
                    const cv::Point2d dd = model.distortNormalized(x);
                    const double ex = dd.x - xd, ey = dd.y - yd;
                    x.x -= ex;
                    x.y -= ey;
                    if (ex * ex + ey * ey < 1e-28)
                        break;
                }
                row[px] = {x.x, x.y};
            }
        }
    });
}

ViewMaps computeViewMaps(const Scene& scene, const Viewpoint& vp, const ViewRays& rays,
                         const RigidTransform& objectPose, const ViewMapsRequest& request) {
    ViewMaps m;
    const cv::Size size = vp.model.size;
    m.size = size;
    const bool camera = vp.sensor >= 0;
    const bool shading = request.shading && camera;
    const bool gt = request.groundTruth;
    m.range.create(size, CV_32F);
    if (shading) {
        for (cv::Mat* map :
             {&m.nir, &m.ambient, &m.projGain, &m.projScatterGain, &m.projU, &m.projV, &m.offset})
            map->create(size, CV_32F);
    }
    if (gt) {
        m.handMask.create(size, CV_8U);
        m.veinMask.create(size, CV_8U);
        m.veinTubeMask.create(size, CV_8U);
        m.transmission.create(size, CV_32F);
        m.projLit.create(size, CV_32F);
    }
    const SceneIntersector world(scene, objectPose);
    const RigidTransform viewToWorld = vp.worldToView.inverse();
    const cv::Vec3d origin = viewToWorld.t;
    const cv::Vec3d up = -scene.forward();
    const geometry::CameraModel& proj = *scene.rig().projector;
    const RigidTransform& worldToProj = *scene.rig().leftToProjector;
    const cv::Vec3d projCentre = worldToProj.centre();
    const double projRef = scene.layout.workingDistanceMm;
    const double projHalfDiag2 =
        0.25 * (proj.size.width * proj.size.width + proj.size.height * proj.size.height);
    const SensorParams sensor =
        camera ? scene.sensors[static_cast<size_t>(vp.sensor)] : SensorParams{};
    const double fx = vp.model.fx();
    const double halfDiag2 = 0.25 * (size.width * size.width + size.height * size.height);
    const double cxImg = 0.5 * (size.width - 1), cyImg = 0.5 * (size.height - 1);
    const size_t veinCount = scene.veins.veins().size();
    const cv::Mat* prange = request.projectorRange;
    const int ss = std::max(1, request.boardSupersampling);

    const auto rows = [&](const cv::Range& rowRange) {
        std::vector<int> cache(veinCount);
        for (int y = rowRange.start; y < rowRange.end; ++y) {
            if (request.stop.stop_requested())
                return;
            std::fill(cache.begin(), cache.end(), -1);
            double hint = -1;
            const auto* nrow = rays.normalized().ptr<cv::Vec2d>(y);
            auto* rangeRow = m.range.ptr<float>(y);
            for (int x = 0; x < size.width; ++x) {
                const cv::Vec3d dView = cv::normalize(cv::Vec3d(nrow[x][0], nrow[x][1], 1.0));
                const cv::Vec3d d = viewToWorld.R * dView;
                const SceneHit hit = world.cast(origin, d, hint);
                rangeRow[x] = hit.material == Material::None
                                  ? std::numeric_limits<float>::quiet_NaN()
                                  : static_cast<float>(hit.t);
                VeinTrace veins;
                if (hit.material == Material::Skin && veinCount > 0)
                    veins = scene.veins.trace(hit.objectPoint, hit.objectDir,
                                              VeinTree::kTraceLengthMm, cache.data());
                if (gt) {
                    m.handMask.at<uint8_t>(y, x) = hit.material == Material::Skin ? 255 : 0;
                    m.veinMask.at<uint8_t>(y, x) = veins.visible ? 255 : 0;
                    m.veinTubeMask.at<uint8_t>(y, x) = veins.inTube ? 255 : 0;
                    m.transmission.at<float>(y, x) = static_cast<float>(veins.transmission);
                }
                if (!shading)
                    continue;
                double nir = 0, amb = 0, pgain = 0, scatter = 0, pu = -1, pv = -1, lit = 0;
                if (hit.material != Material::None) {
                    const cv::Vec3d& n = hit.normal;
                    const double cosView = std::max(0.25, -n.dot(d));
                    const double footprint = hit.t / fx / cosView;
                    Albedo a;
                    switch (hit.material) {
                    case Material::Skin:
                        a = scene.skin.at(hit.uv[0], hit.uv[1], footprint);
                        break;
                    case Material::Table:
                        a = scene.tableMaterial.at(hit.uv[0], hit.uv[1]);
                        break;
                    case Material::Plane:
                        a = scene.planeMaterial.at(hit.uv[0], hit.uv[1]);
                        break;
                    case Material::Wall:
                        a = scene.wallMaterial.at(hit.uv[0], hit.uv[1]);
                        break;
                    case Material::Board: {
                        // Area-average the printed pattern over the pixel (ss x ss samples), the
                        // sub-pixel rays from the local derivative of the ray map.
                        const cv::Vec2d c = nrow[x];
                        const cv::Vec2d gx = x > 0 && x + 1 < size.width
                                                 ? 0.5 * (nrow[x + 1] - nrow[x - 1])
                                                 : cv::Vec2d(1 / fx, 0);
                        const cv::Vec2d* prev =
                            y > 0 ? rays.normalized().ptr<cv::Vec2d>(y - 1) : nullptr;
                        const cv::Vec2d* next =
                            y + 1 < size.height ? rays.normalized().ptr<cv::Vec2d>(y + 1) : nullptr;
                        const cv::Vec2d gy = prev && next ? 0.5 * (next[x] - prev[x])
                                                          : cv::Vec2d(0, 1 / vp.model.fy());
                        double sum = 0;
                        for (int j = 0; j < ss; ++j)
                            for (int i = 0; i < ss; ++i) {
                                const double ox = (i + 0.5) / ss - 0.5, oy = (j + 0.5) / ss - 0.5;
                                const cv::Vec2d q = c + ox * gx + oy * gy;
                                const cv::Vec3d ds =
                                    viewToWorld.R * cv::normalize(cv::Vec3d(q[0], q[1], 1.0));
                                cv::Vec2d xy;
                                sum += world.boardPoint(origin, ds, xy)
                                           ? (scene.board.contains(xy[0], xy[1])
                                                  ? scene.board.albedo(xy[0], xy[1])
                                                  : scene.wallMaterial.at(xy[0], xy[1]).nir)
                                           : 0.0;
                            }
                        const double albedo = sum / (ss * ss);
                        a = {albedo, albedo};
                        break;
                    }
                    case Material::None:
                        break;
                    }
                    const double tv = veins.transmission;
                    const double tVis = 1 - 0.2 * (1 - tv); // veins barely show in visible light
                    const double e = scene.leds.irradiance(hit.point, n);
                    double spec = 0;
                    if (hit.material == Material::Skin) {
                        const cv::Vec3d h =
                            cv::normalize(cv::normalize(scene.leds.centroid() - hit.point) - d);
                        spec = scene.skin.specular *
                               intPow(std::max(0.0, n.dot(h)), scene.skin.shininess) * e;
                    }
                    nir = a.nir * tv * e + spec;
                    amb = scene.ambient * 0.5 * (a.nir + a.visible) * tVis *
                          (0.6 + 0.4 * std::max(0.0, n.dot(up)));
                    // Projector light.
                    const cv::Vec3d q = worldToProj.apply(hit.point);
                    if (q[2] > 1) {
                        const cv::Point2d pp = proj.project(q);
                        const cv::Vec3d toProj = projCentre - hit.point;
                        const double dist = cv::norm(toProj);
                        const double cosP = n.dot(toProj) / dist;
                        if (proj.contains(pp) && cosP > 0) {
                            lit = 1;
                            if (prange) {
                                // Shadow map: lit where no surface is closer to the projector
                                // along this projector pixel; bilinear over the 4 neighbours.
                                const double fxp = std::floor(pp.x), fyp = std::floor(pp.y);
                                const double wx = pp.x - fxp, wy = pp.y - fyp;
                                const int ix = static_cast<int>(fxp), iy = static_cast<int>(fyp);
                                const double eps = 0.4 + 0.002 * dist;
                                lit = 0;
                                for (int k = 0; k < 4; ++k) {
                                    const int sx = std::clamp(ix + (k & 1), 0, proj.size.width - 1);
                                    const int sy =
                                        std::clamp(iy + (k >> 1), 0, proj.size.height - 1);
                                    const float r = prange->at<float>(sy, sx);
                                    const double w =
                                        ((k & 1) ? wx : 1 - wx) * ((k >> 1) ? wy : 1 - wy);
                                    if (!(r + eps < dist))
                                        lit += w;
                                }
                            }
                            const double rp2 = ((pp.x - proj.K(0, 2)) * (pp.x - proj.K(0, 2)) +
                                                (pp.y - proj.K(1, 2)) * (pp.y - proj.K(1, 2))) /
                                               projHalfDiag2;
                            const double e2 = scene.projector.brightness * (projRef * projRef) /
                                              (dist * dist) * (1 - scene.projector.falloff * rp2) *
                                              cosP;
                            pgain = a.visible * tVis * e2 * lit;
                            if (hit.material == Material::Skin) {
                                scatter = pgain * scene.projector.skinScatterShare;
                                pgain -= scatter;
                            }
                            pu = pp.x;
                            pv = pp.y;
                        }
                    }
                }
                if (gt)
                    m.projLit.at<float>(y, x) = static_cast<float>(lit);
                // Sensor fixed patterns: vignetting and PRNU scale all light; DSNU adds.
                const double r2 =
                    ((x - cxImg) * (x - cxImg) + (y - cyImg) * (y - cyImg)) / halfDiag2;
                const double gain = (1 + sensor.vignette2 * r2 + sensor.vignette4 * r2 * r2) *
                                    (1 + sensor.prnu * hashNormal(sensor.fixedPatternSeed, x, y));
                m.nir.at<float>(y, x) = static_cast<float>(nir * gain);
                m.ambient.at<float>(y, x) = static_cast<float>(amb * gain);
                m.projGain.at<float>(y, x) = static_cast<float>(pgain * gain);
                m.projScatterGain.at<float>(y, x) = static_cast<float>(scatter * gain);
                m.projU.at<float>(y, x) = static_cast<float>(pu);
                m.projV.at<float>(y, x) = static_cast<float>(pv);
                m.offset.at<float>(y, x) = static_cast<float>(
                    sensor.dsnuDn * hashNormal(sensor.fixedPatternSeed ^ 0x5bd1e995u, x, y));
            }
        }
    };
    if (request.parallel)
        cv::parallel_for_(cv::Range(0, size.height), rows);
    else
        rows(cv::Range(0, size.height));
    if (request.stop.stop_requested())
        return m;
    if (shading) {
        // Bilinear taps of every lit pixel, full and half projector size.
        m.projTap.create(size, CV_32S);
        m.projFrac.create(size, CV_16UC2);
        m.scatterTap.create(size, CV_32S);
        m.scatterFrac.create(size, CV_16UC2);
        const cv::Size half((proj.size.width + 1) / 2, (proj.size.height + 1) / 2);
        auto tap = [](double x, double y, cv::Size s, int& index, cv::Vec<uint16_t, 2>& frac) {
            x = std::clamp(x, 0.0, s.width - 1.0);
            y = std::clamp(y, 0.0, s.height - 1.0);
            const int ix = std::min(static_cast<int>(x), s.width - 2);
            const int iy = std::min(static_cast<int>(y), s.height - 2);
            index = iy * s.width + ix;
            frac = {static_cast<uint16_t>(std::lround((x - ix) * 65535)),
                    static_cast<uint16_t>(std::lround((y - iy) * 65535))};
        };
        for (int y = 0; y < size.height; ++y)
            for (int x = 0; x < size.width; ++x) {
                const double u = m.projU.at<float>(y, x), v = m.projV.at<float>(y, x);
                if (u < -0.5) {
                    m.projTap.at<int>(y, x) = -1;
                    m.scatterTap.at<int>(y, x) = -1;
                    continue;
                }
                tap(u, v, proj.size, m.projTap.at<int>(y, x),
                    m.projFrac.at<cv::Vec<uint16_t, 2>>(y, x));
                tap(0.5 * (u - 0.5), 0.5 * (v - 0.5), half, m.scatterTap.at<int>(y, x),
                    m.scatterFrac.at<cv::Vec<uint16_t, 2>>(y, x));
            }
        // A few hot pixels.
        SimRandom rng(deriveSeed(sensor.fixedPatternSeed, 77));
        for (int i = 0; i < sensor.hotPixels; ++i) {
            const int x = rng.uniformInt(0, size.width - 1);
            const int y = rng.uniformInt(0, size.height - 1);
            m.offset.at<float>(y, x) += static_cast<float>(rng.uniform(20, 120));
        }
    }
    return m;
}

} // namespace vl::sim
