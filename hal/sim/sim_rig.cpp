// sim_rig.cpp - the factory of the SimRig interface.
#include "hal/sim/sim_rig.h"

#include "hal/sim/live_sim_rig.h"

namespace vl::sim {

Expected<std::unique_ptr<SimRig>> SimRig::tryCreate(const SimRigOptions& options) {
    auto rig = LiveSimRig::make(options);
    if (!rig)
        return rig.error();
    return std::unique_ptr<SimRig>(std::move(*rig));
}

std::unique_ptr<SimRig> SimRig::create(const SimRigOptions& options) {
    auto rig = tryCreate(options);
    return rig ? std::move(*rig) : nullptr;
}

} // namespace vl::sim
