// sim_rig_unavailable.cpp - SimRig::create for a tree without the renderer (issue 3).
//
// The scene renderer lists its sources in renderer_sources.cmake; until it is present, the
// "sim" camera backend reports itself unavailable (createBackends turns the null into an
// error naming camera.backend) instead of every program that links the hal failing to link.
#include "hal/sim/sim_rig.h"

namespace vl::sim {

std::unique_ptr<SimRig> SimRig::create(const SimRigOptions&) {
    return nullptr;
}

} // namespace vl::sim
