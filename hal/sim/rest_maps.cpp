// rest_maps.cpp
#include "hal/sim/rest_maps.h"

#include <algorithm>

namespace vl::sim {

RigRays makeRigRays(const Scene& scene) {
    return {ViewRays(projectorViewpoint(scene).model),
            {ViewRays(cameraViewpoint(scene, io::View::Left).model),
             ViewRays(cameraViewpoint(scene, io::View::Right).model)}};
}

std::unique_ptr<RestMaps> computeRestMaps(const Scene& scene, const RigRays& rays, long rest,
                                          const geometry::RigidTransform& offset,
                                          const RestMapsRequest& request) {
    auto out = std::make_unique<RestMaps>();
    out->rest = rest;
    out->offset = offset;
    const geometry::RigidTransform pose = scene.objectToWorld.after(offset);
    // The projector's range map in this pose: its shadows on the hand and the table.
    ViewMapsRequest preq;
    preq.shading = false;
    preq.parallel = request.parallel;
    preq.stop = request.stop;
    const ViewMaps projector =
        computeViewMaps(scene, projectorViewpoint(scene), rays.projector, pose, preq);
    if (request.stop.stop_requested())
        return nullptr;
    for (io::View view : {io::View::Left, io::View::Right}) {
        RestView& v = out->views[view == io::View::Left ? 0 : 1];
        const Viewpoint vp = cameraViewpoint(scene, view);
        const ViewRays& viewRays = rays.cameras[view == io::View::Left ? 0 : 1];
        ViewMapsRequest req;
        req.groundTruth = true; // the hand mask and range, for the anchors
        req.projectorRange = &projector.range;
        req.parallel = request.parallel;
        req.stop = request.stop;
        v.maps = computeViewMaps(scene, vp, viewRays, pose, req);
        if (request.stop.stop_requested())
            return nullptr;
        // Anchors for the motion homography: skin pixels on a coarse grid.
        const int step = std::max(8, scene.options.cameraSize.width / 40);
        const geometry::RigidTransform viewToWorld = vp.worldToView.inverse();
        for (int y = step / 2; y < v.maps.size.height; y += step)
            for (int x = step / 2; x < v.maps.size.width; x += step) {
                if (v.maps.handMask.at<uint8_t>(y, x) == 0)
                    continue;
                const cv::Vec2d n = viewRays.at(x, y);
                const cv::Vec3d dir = cv::normalize(cv::Vec3d(n[0], n[1], 1.0));
                const cv::Vec3d inCamera = static_cast<double>(v.maps.range.at<float>(y, x)) * dir;
                v.anchors.push_back(viewToWorld.apply(inCamera));
                v.anchorPixels.emplace_back(x, y);
            }
        // Ground-truth maps are not needed while rendering.
        for (cv::Mat* m : {&v.maps.handMask, &v.maps.veinMask, &v.maps.veinTubeMask,
                           &v.maps.transmission, &v.maps.projLit, &v.maps.range})
            m->release();
    }
    return out;
}

} // namespace vl::sim
