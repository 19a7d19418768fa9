// materials.cpp
#include "hal/sim/materials.h"

#include <algorithm>
#include <cmath>

namespace vl::sim {

SkinMaterial SkinMaterial::generate(const HandShape& hand, SimRandom& rng) {
    SkinMaterial m;
    m.baseNir_ = rng.uniform(0.45, 0.65);
    m.baseVis_ = rng.uniform(0.25, 0.55);
    m.slowAmp_ = rng.uniform(0.05, 0.12);
    m.fineAmp_ = rng.uniform(0.02, 0.045);
    m.tendonGain_ = rng.uniform(0.02, 0.06);
    m.specular = rng.uniform(0.01, 0.05);
    m.shininess = rng.uniformInt(15, 40);
    m.slow_ = GradientNoise(rng.next());
    m.fine_ = GradientNoise(rng.next());
    m.tendons_ = hand.tendons();
    m.marks_ = SkinMarks::generate(hand, rng);
    return m;
}

void SkinMaterial::leaveOut(const SceneAblation& without) {
    if (without.tendons)
        tendonGain_ = 0;
    if (without.marks)
        marks_ = SkinMarks{};
    if (without.texture)
        slowAmp_ = fineAmp_ = 0;
}

Albedo SkinMaterial::at(double u, double v, double footprintMm) const {
    const double slow =
        slowAmp_ * (0.7 * slow_.at(u / 25, v / 25) + 0.3 * slow_.at(u / 60 + 3.1, v / 60));
    const double fine =
        fineAmp_ * (0.6 * fine_.at(u / 0.45, v / 0.45) + 0.4 * fine_.at(u / 1.3 + 7.7, v / 1.3));
    double tendon = 0;
    for (const HandRidge& t : tendons_) {
        const cv::Vec2d ab = t.b - t.a, p(u, v);
        const double len2 = ab.dot(ab);
        const double s = std::clamp((p - t.a).dot(ab) / len2, 0.0, 1.0);
        const double d = cv::norm(p - (t.a + s * ab));
        tendon += std::exp(-0.5 * d * d / (t.sigma * t.sigma)) * std::min(1.0, 6 * s * (1 - s));
    }
    const double marks = marks_.transmission(u, v, footprintMm);
    const double shade = (1 + slow + fine) * marks;
    return {baseNir_ * shade * (1 + tendonGain_ * tendon), baseVis_ * shade};
}

FlatMaterial::FlatMaterial(double nir, double visible, double texture, double scaleMm,
                           uint64_t seed)
    : nir_(nir)
    , vis_(visible)
    , texture_(texture)
    , scale_(scaleMm)
    , noise_(seed) {}

Albedo FlatMaterial::at(double u, double v) const {
    const double t = 1 + texture_ * noise_.fbm(u / scale_, v / scale_, 2);
    return {nir_ * t, vis_ * t};
}

bool ChessBoard::contains(double x, double y) const {
    return x >= -2 * squareMm && y >= -2 * squareMm && x <= (cols + 1) * squareMm &&
           y <= (rows + 1) * squareMm;
}

double ChessBoard::albedo(double x, double y) const {
    if (x < -squareMm || y < -squareMm || x >= cols * squareMm || y >= rows * squareMm)
        return white; // margin
    const auto i = static_cast<long>(std::floor(x / squareMm));
    const auto j = static_cast<long>(std::floor(y / squareMm));
    return ((i + j) & 1) == 0 ? black : white;
}

} // namespace vl::sim
