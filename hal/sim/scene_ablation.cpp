// scene_ablation.cpp
#include "hal/sim/scene_ablation.h"

namespace vl::sim {

Expected<SceneAblation> parseSceneAblation(std::string_view list) {
    SceneAblation a;
    while (!list.empty()) {
        const size_t comma = list.find(',');
        const std::string_view name = list.substr(0, comma);
        if (name == "tendons")
            a.tendons = true;
        else if (name == "marks")
            a.marks = true;
        else if (name == "texture")
            a.texture = true;
        else if (name == "noise")
            a.noise = true;
        else
            return Error::badInput("'" + std::string(name) +
                                   "' is not a part of the scene that can be left out (tendons, "
                                   "marks, texture, noise)");
        if (comma == std::string_view::npos)
            break;
        list.remove_prefix(comma + 1);
        if (list.empty())
            return Error::badInput("a part's name is missing after the last comma");
    }
    return a;
}

std::string sceneAblationNames(const SceneAblation& ablation) {
    std::string names;
    const auto add = [&names](bool on, const char* name) {
        if (!on)
            return;
        if (!names.empty())
            names += ',';
        names += name;
    };
    add(ablation.tendons, "tendons");
    add(ablation.marks, "marks");
    add(ablation.texture, "texture");
    add(ablation.noise, "noise");
    return names;
}

} // namespace vl::sim
