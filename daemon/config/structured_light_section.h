// structured_light_section.h - the [structured_light] section: binds every field of
// structured_light::StructuredLightParams to its TOML key (documented in config/veinlight.toml).
#pragma once

#include "daemon/config/schema.h"
#include "pipeline/structured_light/structured_light_params.h"

namespace vl::config {

void bindStructuredLight(SectionSchema& s, structured_light::StructuredLightParams& p);

} // namespace vl::config
