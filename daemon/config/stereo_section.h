// stereo_section.h - the [stereo] section: binds every field of stereo::StereoParams to its
// TOML key (documented in config/veinlight.toml).
#pragma once

#include "daemon/config/schema.h"
#include "pipeline/stereo/stereo_params.h"

namespace vl::config {

void bindStereo(SectionSchema& s, stereo::StereoParams& p);

} // namespace vl::config
