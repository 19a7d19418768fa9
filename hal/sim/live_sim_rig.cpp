// live_sim_rig.cpp
#include "hal/sim/live_sim_rig.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <utility>

namespace vl::sim {

using geometry::RigidTransform;

namespace {

// Solves the 8x8 system A x = b in place (Gaussian elimination with partial pivoting); false if
// singular. Written out because cv::solve may allocate, and this runs every moving frame.
bool solve8(double A[8][8], double b[8]) {
    for (int c = 0; c < 8; ++c) {
        int pivot = c;
        for (int r = c + 1; r < 8; ++r)
            if (std::abs(A[r][c]) > std::abs(A[pivot][c]))
                pivot = r;
        if (std::abs(A[pivot][c]) < 1e-12)
            return false;
        if (pivot != c) {
            for (int k = 0; k < 8; ++k)
                std::swap(A[c][k], A[pivot][k]);
            std::swap(b[c], b[pivot]);
        }
        for (int r = c + 1; r < 8; ++r) {
            const double f = A[r][c] / A[c][c];
            for (int k = c; k < 8; ++k)
                A[r][k] -= f * A[c][k];
            b[r] -= f * b[c];
        }
    }
    for (int c = 7; c >= 0; --c) {
        for (int k = c + 1; k < 8; ++k)
            b[c] -= A[c][k] * b[k];
        b[c] /= A[c][c];
    }
    return true;
}

} // namespace

Expected<std::unique_ptr<LiveSimRig>> LiveSimRig::make(const SimRigOptions& options) {
    if (options.cameraSize.width < 64 || options.cameraSize.height < 64 ||
        options.projectorSize.width < 64 || options.projectorSize.height < 64)
        return Error::badInput("sim: camera and projector sizes must be at least 64x64");
    MotionOptions mo;
    mo.script = options.motion;
    mo.amplitudeMm = options.motionAmplitudeMm;
    mo.stillS = options.stillS;
    mo.movingS = options.movingS;
    mo.seed =
        deriveSeed(static_cast<uint64_t>(options.seed), static_cast<uint64_t>(SeedStream::Motion));
    auto motion = MotionScript::make(mo);
    if (!motion)
        return motion.error().in("sim");
    auto rig = std::make_unique<LiveSimRig>(Key{});
    rig->motion_ = *motion;
    SceneOptions so;
    so.cameraSize = options.cameraSize;
    so.projectorSize = options.projectorSize;
    rig->scene_ = makeHandScene(static_cast<uint64_t>(options.seed), so);
    const Scene& s = rig->scene_;
    rig->rays_ = makeRigRays(s);
    rig->restMaps_ = computeRestMaps(s, rig->rays_, 0, {});
    for (io::View view : {io::View::Left, io::View::Right}) {
        PerView& v = rig->views_[view == io::View::Left ? 0 : 1];
        const Viewpoint vp = cameraViewpoint(s, view);
        v.composer = std::make_unique<FrameComposer>(s.options.cameraSize, s.options.projectorSize);
        v.model = vp.model;
        v.worldToCamera = vp.worldToView;
    }
    if (options.restRenders && rig->motion_.hasRests() && options.motionAmplitudeMm > 0)
        rig->prefetcher_ = std::make_unique<RestMapsPrefetcher>(
            rig->scene_, rig->rays_, rig->motion_, std::move(rig->restMaps_));
    return rig;
}

RigidTransform LiveSimRig::handPose(double t) const {
    return scene_.objectToWorld.after(motion_.offset(t));
}

std::shared_ptr<const RestMaps> LiveSimRig::mapsFor(double t) {
    return prefetcher_ ? prefetcher_->mapsFor(t) : restMaps_;
}

long LiveSimRig::mapsRest(double t) {
    return mapsFor(t)->rest;
}

cv::Matx33d LiveSimRig::motionWarp(io::View view, double t) {
    return warpFrom(*mapsFor(t), view, t);
}

cv::Matx33d LiveSimRig::warpFrom(const RestMaps& maps, io::View view, double t) const {
    const PerView& v = views_[view == io::View::Left ? 0 : 1];
    const RestView& rv = maps.views[view == io::View::Left ? 0 : 1];
    // The hand's motion from the maps' pose to its pose at t (world frame).
    const RigidTransform motion =
        handPose(t).after(scene_.objectToWorld.after(maps.offset).inverse());
    // Least-squares homography from where the anchors are now to where they were (pixels,
    // centred and scaled for conditioning): h33 = 1, two equations per anchor.
    const double c = 0.5 * v.model.size.width, k = 2.0 / v.model.size.width;
    double A[8][8] = {}, b[8] = {};
    for (size_t i = 0; i < rv.anchors.size(); ++i) {
        const cv::Point2d now = v.model.project(v.worldToCamera.apply(motion.apply(rv.anchors[i])));
        const double x = (now.x - c) * k, y = (now.y - c) * k;
        const double u = (rv.anchorPixels[i].x - c) * k, w = (rv.anchorPixels[i].y - c) * k;
        const double rows[2][9] = {{x, y, 1, 0, 0, 0, -x * u, -y * u, u},
                                   {0, 0, 0, x, y, 1, -x * w, -y * w, w}};
        for (const auto& r : rows)
            for (int a = 0; a < 8; ++a) {
                for (int e = 0; e < 8; ++e)
                    A[a][e] += r[a] * r[e];
                b[a] += r[a] * r[8];
            }
    }
    if (rv.anchors.size() < 8 || !solve8(A, b))
        return cv::Matx33d::eye();
    const cv::Matx33d Hn(b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], 1);
    // Undo the normalisation: pixel -> normalised -> homography -> pixel.
    const cv::Matx33d N(k, 0, -c * k, 0, k, -c * k, 0, 0, 1);
    const cv::Matx33d Ninv(1 / k, 0, c, 0, 1 / k, c, 0, 0, 1);
    return Ninv * Hn * N;
}

uint64_t LiveSimRig::exposureNoiseSeed(uint64_t sceneSeed, io::View view, double tSeconds,
                                       double exposureS, double gain) {
    return deriveSeed(sceneSeed ^ (view == io::View::Left ? 0x11u : 0x22u),
                      std::bit_cast<uint64_t>(tSeconds) ^ (std::bit_cast<uint64_t>(exposureS) * 3) ^
                          (std::bit_cast<uint64_t>(gain) * 7));
}

void LiveSimRig::render(io::View view, double tSeconds, double exposureS, double gain,
                        const Illumination& light, cv::Mat& out) {
    PerView& v = views_[view == io::View::Left ? 0 : 1];
    const double tMid = tSeconds + 0.5 * exposureS;
    // Held for the whole render: the prefetcher frees replaced maps only once nobody holds them.
    const std::shared_ptr<const RestMaps> maps = mapsFor(tMid);
    const RigidTransform offset = motion_.offset(tMid);
    const bool moved =
        cv::norm(offset.t - maps->offset.t) > 1e-6 || cv::norm(offset.R - maps->offset.R) > 1e-9;
    cv::Matx33d warp;
    ExposureRequest req;
    req.exposureS = exposureS;
    req.gain = gain;
    if (moved) {
        warp = warpFrom(*maps, view, tMid);
        req.warp = &warp;
    }
    // The same exposure renders the same noise; a different time or view, different noise.
    req.noiseSeed = exposureNoiseSeed(scene_.seed, view, tSeconds, exposureS, gain);
    v.composer->compose(maps->views[view == io::View::Left ? 0 : 1].maps,
                        scene_.sensors[view == io::View::Left ? 0 : 1], scene_.projector, light,
                        req, out);
}

} // namespace vl::sim
