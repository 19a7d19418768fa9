// scene_ablation.h - parts of a simulated hand that can be left out, to measure what each one
// costs a method: `veinlight simulate --kind hand --without tendons,marks,texture,noise`.
//
// The device's captures, the tests' scenes and every figure of the issues are rendered with
// nothing left out. A scene with a part left out is otherwise the seed's own: the random draws
// are the same, only the part's effect is zeroed after them (the veins may still end elsewhere
// when the relief they are placed under changes). docs/simulator.md, "What each part costs",
// gives the measured figures.
#pragma once

#include <string>
#include <string_view>

#include "pipeline/base/expected.h"

namespace vl::sim {

struct SceneAblation {
    bool tendons = false; // the extensor-tendon ridges: their relief and their brighter skin
    bool marks = false;   // hairs, creases, the micro-relief lines and freckles
    bool texture = false; // the skin's slow and fine albedo variation
    bool noise = false;   // the sensor noise of the NIR frames (shot, read, row): the mean image

    [[nodiscard]] bool any() const { return tendons || marks || texture || noise; }
    bool operator==(const SceneAblation&) const = default;
};

// "tendons,marks" -> {tendons, marks}; "" -> nothing left out. An unknown name is bad input
// naming it and the known ones.
Expected<SceneAblation> parseSceneAblation(std::string_view list);
// The inverse: the names, comma-separated, in a fixed order ("" when nothing is left out).
[[nodiscard]] std::string sceneAblationNames(const SceneAblation& ablation);

} // namespace vl::sim
