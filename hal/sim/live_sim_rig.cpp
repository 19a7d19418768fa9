// live_sim_rig.cpp
#include "hal/sim/live_sim_rig.h"

#include <bit>
#include <cmath>

namespace vl::sim {

using geometry::RigidTransform;

namespace {

// Least-squares plane through the skin points a camera sees (every 8th pixel).
void fitPlane(const ViewMaps& maps, const ViewRays& rays, cv::Vec3d& normal, double& d) {
    cv::Matx33d scatter = cv::Matx33d::zeros();
    cv::Vec3d mean(0, 0, 0);
    std::vector<cv::Vec3d> pts;
    for (int y = 0; y < maps.size.height; y += 8)
        for (int x = 0; x < maps.size.width; x += 8) {
            if (maps.handMask.at<uint8_t>(y, x) == 0)
                continue;
            const cv::Vec2d n = rays.at(x, y);
            const cv::Vec3d dir = cv::normalize(cv::Vec3d(n[0], n[1], 1.0));
            pts.push_back(static_cast<double>(maps.range.at<float>(y, x)) * dir);
        }
    if (pts.size() < 3) {
        normal = {0, 0, 1};
        d = 350;
        return;
    }
    for (const cv::Vec3d& p : pts)
        mean += p;
    mean /= static_cast<double>(pts.size());
    for (const cv::Vec3d& p : pts) {
        const cv::Vec3d q = p - mean;
        scatter += q * q.t();
    }
    cv::Matx31d w;
    cv::Matx33d u, vt;
    cv::SVD::compute(scatter, w, u, vt);
    normal = cv::Vec3d(vt(2, 0), vt(2, 1), vt(2, 2));
    if (normal[2] < 0)
        normal = -normal;
    d = normal.dot(mean);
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
        fitPlane(v.maps, rays, v.planeNormal, v.planeD);
        // Ground-truth maps are not needed while rendering.
        for (cv::Mat* m : {&v.maps.handMask, &v.maps.veinMask, &v.maps.veinTubeMask,
                           &v.maps.transmission, &v.maps.projLit, &v.maps.range})
            m->release();
        v.composer = std::make_unique<FrameComposer>(s.options.cameraSize, s.options.projectorSize);
        v.K = vp.model.K;
        v.Kinv = vp.model.K.inv();
        v.worldToCamera = vp.worldToView;
    }
    return rig;
}

RigidTransform LiveSimRig::handPose(double t) const {
    return scene_.objectToWorld.after(motion_.offset(t));
}

cv::Matx33d LiveSimRig::motionWarp(io::View view, double t) const {
    const PerView& v = views_[view == io::View::Left ? 0 : 1];
    // Motion in this camera's frame: X_now = Rc X_rest + tc.
    const RigidTransform world = handPose(t).after(scene_.objectToWorld.inverse());
    const RigidTransform cam = v.worldToCamera.after(world).after(v.worldToCamera.inverse());
    // Points of the plane n.X = d move by the homography Rc + tc n^T / d (normalised
    // coordinates); render() needs the inverse, from this frame's pixel to the rest pixel.
    const cv::Matx33d Hn =
        cam.R + cv::Matx31d(cam.t) *
                    cv::Matx13d(v.planeNormal[0], v.planeNormal[1], v.planeNormal[2]) *
                    (1.0 / v.planeD);
    return v.K * Hn.inv() * v.Kinv;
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
