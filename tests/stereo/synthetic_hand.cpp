// synthetic_hand.cpp - see synthetic_hand.h.
#include "tests/stereo/synthetic_hand.h"

#include "hal/sim/frame_truth.h"
#include "hal/sim/scene.h"

namespace vl::stereo_test {

SyntheticHand makeSyntheticHand(uint64_t seed, bool withSkin) {
    SyntheticHand h;
    const sim::Scene scene = sim::makeHandScene(seed);
    h.rig = scene.rig();
    h.veins = sim::trueVeins(scene, scene.objectToWorld);
    h.left = sim::trueCentrelines(scene, scene.objectToWorld, io::View::Left, h.veins);
    h.right = sim::trueCentrelines(scene, scene.objectToWorld, io::View::Right, h.veins);
    if (withSkin) {
        std::vector<cv::Vec3f> points, normals;
        sim::surfacePoints(scene, scene.objectToWorld, 0.5, points, normals);
        std::vector<cv::Point3f> cloud(points.begin(), points.end());
        // Sampled every 0.5 mm (about 3 px): one point per node suffices.
        structured_light::SkinModelParams p;
        p.minPointsPerNode = 1;
        p.gridStepPx = 6;
        h.skin = std::make_shared<structured_light::SkinModel>(
            structured_light::SkinModel::build(cloud, h.rig.left, p));
    }
    return h;
}

} // namespace vl::stereo_test
