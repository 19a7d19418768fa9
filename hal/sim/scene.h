// scene.h - one simulated scene: the rig, the object in front of it and the light.
//
// A scene is a deterministic function of its seed (and kind and options): the rig, the LED ring
// and the sensors come from the seed's "rig" stream, so a hand, a plane and a calibration capture
// with the same seed share one rig (calibrate on `--kind calib --seed 7`, then measure on
// `--kind hand --seed 7`); the object comes from the kind's own stream.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "hal/sim/hand_shape.h"
#include "hal/sim/height_field.h"
#include "hal/sim/led_ring.h"
#include "hal/sim/materials.h"
#include "hal/sim/rig_generator.h"
#include "hal/sim/scene_ablation.h"
#include "hal/sim/sensor_params.h"
#include "hal/sim/vein_tree.h"
#include "pipeline/geometry/rig.h"

namespace vl::sim {

// Bumped whenever a seed's scene or rendering changes: ground truth written by another version
// is refused rather than misread (ground_truth.h).
inline constexpr int kSimulatorVersion = 1;

enum class SceneKind { Hand, Plane, Board };
[[nodiscard]] const char* sceneKindName(SceneKind kind);

// The projector as a light source.
struct ProjectorOptics {
    double brightness = 5.0;   // irradiance of full white at the working distance, LED ring = 1
    double blackLevel = 0.002; // light emitted for black, relative to white
    double defocusPx = 0.7;    // Gaussian sigma of the defocus, projector pixels
    double falloff = 0.15;     // brightness loss at the corners of its image
    // Response of the (unfiltered) cameras to the projector's B, G, R primaries.
    cv::Vec3d bgrResponse{0.30, 0.36, 0.34};
    // Skin is translucent: most of the projected light re-emerges after scattering under the
    // skin, spread over about a millimetre, which washes out fine stripes (the classic trouble of
    // structured light on skin). `skinScatterShare` of the light on skin takes that path, blurred
    // by `skinScatterPx` projector pixels (Gaussian sigma); the rest is reflected directly.
    double skinScatterShare = 0.7;
    double skinScatterPx = 3.5;
};

struct SceneOptions {
    cv::Size cameraSize{1280, 1024};
    cv::Size projectorSize{1280, 720};
    double planeTiltDeg = 0;    // plane kind: angle between its normal and the rig's axis
    double planeAzimuthDeg = 0; // plane kind: direction of the tilt axis (0 = the baseline)
    SceneAblation without;      // hand kind: parts left out (nothing for every real use)
    // hand kind: turned by this much more about the rig's axis than the seed turns it, degrees
    // (0 for every real use: the hand lies along the baseline; 90 puts it across, so that its
    // veins cross the epipolar lines, to measure what the rig's orientation costs the stereo).
    double handTurnDeg = 0;
};

struct Scene {
    SceneKind kind = SceneKind::Hand;
    uint64_t seed = 1;
    SceneOptions options;
    RigLayout layout;
    // Rest pose of the object frame (hand frame, plane frame or board frame) -> world.
    geometry::RigidTransform objectToWorld;

    // Hand and plane: the surface as a height field in the object frame.
    HeightField surface;
    bool table = false; // hand: a table at z = 0 of the rest object frame, fixed in the world
    HandShape hand;
    VeinTree veins;
    SkinMaterial skin;
    FlatMaterial tableMaterial;
    FlatMaterial planeMaterial;
    // Board: the chessboard at z = 0 of the object frame, a wall behind it.
    ChessBoard board;
    FlatMaterial wallMaterial;
    double wallDistanceMm = 700; // along the rig axis

    LedRing leds;
    double ambient = 0.04; // room light, relative to the LED ring
    ProjectorOptics projector;
    std::array<SensorParams, 2> sensors; // left, right

    [[nodiscard]] const geometry::Rig& rig() const { return layout.rig; }
    // The rig's axis (unit, world frame): from the cameras towards the scene.
    [[nodiscard]] cv::Vec3d forward() const;
};

Scene makeHandScene(uint64_t seed, const SceneOptions& options = {});
Scene makePlaneScene(uint64_t seed, const SceneOptions& options);
// A board scene; its pose is set per calibration pose (see board_poses.h).
Scene makeBoardScene(uint64_t seed, const SceneOptions& options);

// Sub-stream identifiers for deriveSeed().
enum class SeedStream : uint64_t { Rig = 1, Hand = 2, Plane = 3, Board = 4, Noise = 5, Motion = 6 };

} // namespace vl::sim
