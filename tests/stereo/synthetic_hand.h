// synthetic_hand.h - a simulated hand without rendering: the scene of a seed (hal/sim), its true
// veins and their visible 2D centrelines in both views, and the true skin as a SkinModel. The
// fast fixture of the unit tests (a fraction of a second, where a rendered capture takes tens).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "hal/sim/truth_files.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/structured_light/skin_model.h"

namespace vl::stereo_test {

struct SyntheticHand {
    geometry::Rig rig;
    std::vector<sim::TrueVein> veins;
    sim::ViewCentrelines left, right;
    std::shared_ptr<const structured_light::SkinModel> skin; // the true skin
};

SyntheticHand makeSyntheticHand(uint64_t seed, bool withSkin = true);

} // namespace vl::stereo_test
