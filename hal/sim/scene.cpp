// scene.cpp - drawing a scene from its seed.
#include "hal/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vl::sim {

using geometry::RigidTransform;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Rig, LEDs, sensors, ambient and projector optics: shared by every kind for one seed.
Scene commonScene(SceneKind kind, uint64_t seed, const SceneOptions& options) {
    Scene s;
    s.kind = kind;
    s.seed = seed;
    s.options = options;
    SimRandom rng(deriveSeed(seed, static_cast<uint64_t>(SeedStream::Rig)));
    s.layout = generateRig(rng, options.cameraSize, options.projectorSize);
    const cv::Vec3d forward = s.forward();
    const cv::Vec3d right = s.layout.centreToWorld.R * cv::Vec3d(1, 0, 0);
    const cv::Vec3d centre = s.layout.centreToWorld.apply({0, 0, -5});
    s.leds = LedRing::generate(centre, forward, right, s.layout.aim, rng);
    const double areaScale = options.cameraSize.area() / (1280.0 * 1024.0);
    for (SensorParams& p : s.sensors) {
        p.readNoiseE = rng.uniform(4, 8);
        p.rowNoiseDn = rng.uniform(0.15, 0.35);
        p.lensBlurPx = rng.uniform(0.45, 0.7);
        p.vignette2 = rng.uniform(-0.3, -0.18);
        p.vignette4 = rng.uniform(0.0, 0.05);
        p.prnu = rng.uniform(0.005, 0.012);
        p.dsnuDn = rng.uniform(0.2, 0.4);
        p.hotPixels = static_cast<int>(rng.uniform(10, 60) * areaScale);
        p.fixedPatternSeed = rng.next();
    }
    s.ambient = rng.uniform(0.02, 0.06);
    s.projector.blackLevel = rng.uniform(0.001, 0.004);
    s.projector.defocusPx = rng.uniform(0.5, 0.9);
    s.projector.falloff = rng.uniform(0.1, 0.25);
    // Subsurface scattering of visible light in skin: 70-85 % of the light, 0.4-0.8 mm.
    s.projector.skinScatterShare = rng.uniform(0.7, 0.85);
    const double scatterMm = rng.uniform(0.4, 0.8);
    s.projector.skinScatterPx = scatterMm * s.rig().projector->fx() / s.layout.workingDistanceMm;
    return s;
}

} // namespace

const char* sceneKindName(SceneKind kind) {
    switch (kind) {
    case SceneKind::Hand:
        return "hand";
    case SceneKind::Plane:
        return "plane";
    case SceneKind::Board:
        return "calib";
    }
    return "?";
}

cv::Vec3d Scene::forward() const {
    return layout.centreToWorld.R * cv::Vec3d(0, 0, 1);
}

Scene makeHandScene(uint64_t seed, const SceneOptions& options) {
    Scene s = commonScene(SceneKind::Hand, seed, options);
    SimRandom rng(deriveSeed(seed, static_cast<uint64_t>(SeedStream::Hand)));
    s.hand = HandShape::random(rng);
    if (options.without.tendons)
        s.hand.flattenTendons();
    s.table = true;

    // Pose: the hand lies across the view (fingers to the left or right), turned by up to 20
    // degrees, its dorsum top near the aim point, the table tilted by up to ~6 degrees.
    const cv::Vec3d forward = s.forward();
    const cv::Vec3d right = s.layout.centreToWorld.R * cv::Vec3d(1, 0, 0);
    const cv::Vec3d down = s.layout.centreToWorld.R * cv::Vec3d(0, 1, 0);
    const double tiltX = rng.normal(0, 3 * kDeg);
    const double tiltY = rng.normal(0, 3 * kDeg);
    const cv::Vec3d z = rotationAbout(right, tiltX) * (rotationAbout(down, tiltY) * forward);
    const double turn = rng.uniform(-20, 20) * kDeg;
    const double flip = rng.chance(0.5) ? std::numbers::pi : 0.0;
    const cv::Vec3d u = rotationAbout(z, turn + flip + options.handTurnDeg * kDeg) * right;
    const double dx = rng.uniform(-10, 10);
    const double dy = rng.uniform(-10, 10);
    const cv::Vec3d origin = s.layout.aim + s.hand.topHeight() * forward + dx * right + dy * down;
    s.objectToWorld = frameFromAxes(origin, u, z);

    // Sample the surface where any camera or projector ray can meet it (+ room to move).
    const cv::Rect2d hand = s.hand.extent();
    const double half = 0.75 * s.layout.workingDistanceMm; // beyond every device's field of view
    const double u0 = std::max(hand.x, -half), u1 = std::min(hand.x + hand.width, half);
    const double v0 = std::max(hand.y, -half), v1 = std::min(hand.y + hand.height, half);
    const double step = 0.25;
    const HandShape& shape = s.hand;
    s.surface = HeightField(u0 - 2, v0 - 2, step, static_cast<int>((u1 - u0 + 4) / step) + 1,
                            static_cast<int>((v1 - v0 + 4) / step) + 1,
                            [&shape](double a, double b) { return shape.height(a, b); });

    VeinOptics optics;
    optics.maxContrast = rng.uniform(0.35, 0.5);
    optics.attenuationMm = rng.uniform(1.6, 2.2);
    s.veins = VeinTree::generate(s.hand, s.surface, optics, rng);
    s.skin = SkinMaterial::generate(s.hand, rng);
    s.skin.leaveOut(options.without);
    const double tableNir = rng.uniform(0.05, 0.12);
    const double tableVis = rng.uniform(0.04, 0.10);
    s.tableMaterial = FlatMaterial(tableNir, tableVis, 0.15, 1.2, rng.next());
    // Projector white on this skin at the scan settings (6 ms, gain 1) is about 180 DN.
    const double skinVis = s.skin.at(0, 0, 0.15).visible;
    s.projector.brightness = 180.0 / (skinVis * s.sensors[0].dnPerUnit * 0.006);
    return s;
}

Scene makePlaneScene(uint64_t seed, const SceneOptions& options) {
    Scene s = commonScene(SceneKind::Plane, seed, options);
    SimRandom rng(deriveSeed(seed, static_cast<uint64_t>(SeedStream::Plane)));
    const cv::Vec3d forward = s.forward();
    const cv::Vec3d right = s.layout.centreToWorld.R * cv::Vec3d(1, 0, 0);
    const cv::Vec3d axis = rotationAbout(forward, options.planeAzimuthDeg * kDeg) * right;
    const cv::Vec3d z = rotationAbout(axis, options.planeTiltDeg * kDeg) * forward;
    const double along = rng.uniform(-5, 5);
    s.objectToWorld = frameFromAxes(s.layout.aim + along * forward, right, z);
    s.surface = HeightField(-300, -300, 200, 4, 4, [](double, double) { return 0.0; });
    const double nir = rng.uniform(0.7, 0.8);
    const double vis = rng.uniform(0.7, 0.8);
    s.planeMaterial = FlatMaterial(nir, vis, 0.02, 2.0, rng.next());
    s.projector.brightness = 5.0;
    return s;
}

Scene makeBoardScene(uint64_t seed, const SceneOptions& options) {
    Scene s = commonScene(SceneKind::Board, seed, options);
    SimRandom rng(deriveSeed(seed, static_cast<uint64_t>(SeedStream::Board)));
    s.board.cols = 9;
    s.board.rows = 6;
    s.board.squareMm = 12;
    s.board.white = rng.uniform(0.8, 0.88);
    s.board.black = rng.uniform(0.04, 0.08);
    s.wallMaterial = FlatMaterial(0.15, 0.12, 0.1, 5.0, rng.next());
    s.wallDistanceMm = 700;
    s.objectToWorld = frameFromAxes(s.layout.aim, {1, 0, 0}, s.forward());
    s.projector.brightness = 5.0;
    return s;
}

} // namespace vl::sim
