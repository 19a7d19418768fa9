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
    const Viewpoint pv = projectorViewpoint(s);
    ViewMapsRequest preq;
    preq.shading = false;
    const ViewMaps pmaps = computeViewMaps(s, pv, ViewRays(pv.model), s.objectToWorld, preq);
    for (io::View view : {io::View::Left, io::View::Right}) {
        PerView& v = rig->views_[view == io::View::Left ? 0 : 1];
        const Viewpoint vp = cameraViewpoint(s, view);
        const ViewRays rays(vp.model);
        ViewMapsRequest req;
        req.groundTruth = true; // the hand mask and range, for the motion plane
        req.projectorRange = &pmaps.range;
        v.maps = computeViewMaps(s, vp, rays, s.objectToWorld, req);
        // Anchors for the motion homography: skin pixels on a coarse grid.
        const int step = std::max(8, s.options.cameraSize.width / 40);
        for (int y = step / 2; y < v.maps.size.height; y += step)
            for (int x = step / 2; x < v.maps.size.width; x += step) {
                if (v.maps.handMask.at<uint8_t>(y, x) == 0)
                    continue;
                const cv::Vec2d n = rays.at(x, y);
                const cv::Vec3d dir = cv::normalize(cv::Vec3d(n[0], n[1], 1.0));
                const cv::Vec3d inCamera = static_cast<double>(v.maps.range.at<float>(y, x)) * dir;
                v.anchors.push_back(vp.worldToView.inverse().apply(inCamera));
                v.anchorPixels.emplace_back(x, y);
            }
        // Ground-truth maps are not needed while rendering.
        for (cv::Mat* m : {&v.maps.handMask, &v.maps.veinMask, &v.maps.veinTubeMask,
                           &v.maps.transmission, &v.maps.projLit, &v.maps.range})
            m->release();
        v.composer = std::make_unique<FrameComposer>(s.options.cameraSize, s.options.projectorSize);
        v.model = vp.model;
        v.worldToCamera = vp.worldToView;
    }
    return rig;
}

RigidTransform LiveSimRig::handPose(double t) const {
    return scene_.objectToWorld.after(motion_.offset(t));
}

cv::Matx33d LiveSimRig::motionWarp(io::View view, double t) const {
    const PerView& v = views_[view == io::View::Left ? 0 : 1];
    const RigidTransform motion = handPose(t).after(scene_.objectToWorld.inverse());
    // Least-squares homography from where the anchors are now to where they were (pixels,
    // centred and scaled for conditioning): h33 = 1, two equations per anchor.
    const double c = 0.5 * v.model.size.width, k = 2.0 / v.model.size.width;
    double A[8][8] = {}, b[8] = {};
    for (size_t i = 0; i < v.anchors.size(); ++i) {
        const cv::Point2d now = v.model.project(v.worldToCamera.apply(motion.apply(v.anchors[i])));
        const double x = (now.x - c) * k, y = (now.y - c) * k;
        const double u = (v.anchorPixels[i].x - c) * k, w = (v.anchorPixels[i].y - c) * k;
        const double rows[2][9] = {{x, y, 1, 0, 0, 0, -x * u, -y * u, u},
                                   {0, 0, 0, x, y, 1, -x * w, -y * w, w}};
        for (const auto& r : rows)
            for (int a = 0; a < 8; ++a) {
                for (int e = 0; e < 8; ++e)
                    A[a][e] += r[a] * r[e];
                b[a] += r[a] * r[8];
            }
    }
    if (v.anchors.size() < 8 || !solve8(A, b))
        return cv::Matx33d::eye();
    const cv::Matx33d Hn(b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], 1);
    // Undo the normalisation: pixel -> normalised -> homography -> pixel.
    const cv::Matx33d N(k, 0, -c * k, 0, k, -c * k, 0, 0, 1);
    const cv::Matx33d Ninv(1 / k, 0, c, 0, 1 / k, c, 0, 0, 1);
    return Ninv * Hn * N;
}

void LiveSimRig::render(io::View view, double tSeconds, double exposureS, double gain,
                        const Illumination& light, cv::Mat& out) {
    PerView& v = views_[view == io::View::Left ? 0 : 1];
    const double tMid = tSeconds + 0.5 * exposureS;
    const RigidTransform offset = motion_.offset(tMid);
    const bool moved = cv::norm(offset.t) > 1e-6 || cv::norm(offset.R - cv::Matx33d::eye()) > 1e-9;
    cv::Matx33d warp;
    ExposureRequest req;
    req.exposureS = exposureS;
    req.gain = gain;
    if (moved) {
        warp = motionWarp(view, tMid);
        req.warp = &warp;
    }
    // The same exposure renders the same noise; a different time or view, different noise.
    req.noiseSeed =
        deriveSeed(scene_.seed ^ (view == io::View::Left ? 0x11u : 0x22u),
                   std::bit_cast<uint64_t>(tSeconds) ^ (std::bit_cast<uint64_t>(exposureS) * 3) ^
                       (std::bit_cast<uint64_t>(gain) * 7));
    v.composer->compose(v.maps, scene_.sensors[view == io::View::Left ? 0 : 1], scene_.projector,
                        light, req, out);
}

} // namespace vl::sim
