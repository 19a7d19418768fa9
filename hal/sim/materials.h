// materials.h - how bright each surface of a simulated scene is, in NIR (850 nm, LED light)
// and in the projector's visible light.
//
// Skin: a base albedo per seed (skin type) with a slow variation over centimetres, a fine
// texture at the scale of the skin's pores and micro-relief, brighter bands over the extensor
// tendons (tendon scatters more), and the dark marks of SkinMarks. Table: a dark diffuse cloth.
// Plane target: a matte white card. Chessboard: toner black and paper white (toner is black in
// NIR too, unlike dye ink).
#pragma once

#include <opencv2/core.hpp>

#include "hal/sim/gradient_noise.h"
#include "hal/sim/hand_shape.h"
#include "hal/sim/scene_ablation.h"
#include "hal/sim/sim_random.h"
#include "hal/sim/skin_marks.h"

namespace vl::sim {

struct Albedo {
    double nir = 0.5;
    double visible = 0.4;
};

class SkinMaterial {
public:
    SkinMaterial() = default;
    static SkinMaterial generate(const HandShape& hand, SimRandom& rng);
    [[nodiscard]] Albedo at(double u, double v, double footprintMm) const;
    [[nodiscard]] const SkinMarks& marks() const { return marks_; }
    // Zeroes what `without` names (scene_ablation.h): the tendons' brighter skin, the marks,
    // the slow and fine albedo variation. The mean albedo stays.
    void leaveOut(const SceneAblation& without);
    // Specular (sweat/sebum) reflection strength and Blinn-Phong exponent.
    double specular = 0.03;
    int shininess = 30;

private:
    double baseNir_ = 0.55, baseVis_ = 0.4;
    double slowAmp_ = 0.08, fineAmp_ = 0.03;
    double tendonGain_ = 0.04;
    GradientNoise slow_, fine_;
    std::vector<HandRidge> tendons_;
    SkinMarks marks_;
};

class FlatMaterial {
public:
    FlatMaterial() = default;
    // A diffuse surface of albedo `nir`/`visible` with a texture of relative amplitude
    // `texture` at `scaleMm`.
    FlatMaterial(double nir, double visible, double texture, double scaleMm, uint64_t seed);
    [[nodiscard]] Albedo at(double u, double v) const;

private:
    double nir_ = 0.1, vis_ = 0.1, texture_ = 0.1, scale_ = 1;
    GradientNoise noise_;
};

// The printed calibration chessboard: `cols` x `rows` inner corners, `squareMm` squares, a white
// margin of one square around the squares. Board frame: origin at the first inner corner, x along
// a row of corners, y down the columns, z into the board (the printed side faces -z).
struct ChessBoard {
    int cols = 9, rows = 6;
    double squareMm = 15;
    double white = 0.85, black = 0.06;
    // Whether (x, y) (board frame) is on the board, and its albedo there.
    [[nodiscard]] bool contains(double x, double y) const;
    [[nodiscard]] double albedo(double x, double y) const;
};

} // namespace vl::sim
