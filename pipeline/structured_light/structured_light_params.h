// structured_light_params.h - every parameter of a skin scan, as the [structured_light] section
// of the configuration binds them (daemon/config/structured_light_section.cpp).
#pragma once

#include "pipeline/structured_light/gray_code_decoder.h"
#include "pipeline/structured_light/skin_model.h"
#include "pipeline/structured_light/skin_reconstructor.h"

namespace vl::structured_light {

struct StructuredLightParams {
    DecoderParams decoder;
    ReconstructionParams reconstruction;
    SkinModelParams model;
    // A view in which fewer than this share of the lit pixels decode does not show the
    // patterns of the layout (wrong pattern set, moved hand, projector off): the scan fails.
    double minDecodedShare = 0.05;

    bool operator==(const StructuredLightParams&) const = default;
};

} // namespace vl::structured_light
