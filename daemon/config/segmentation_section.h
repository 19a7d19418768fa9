// segmentation_section.h - the [segmentation] section: binds every field of
// segmentation::SegmentationParams to its TOML key (documented in config/veinlight.toml).
#pragma once

#include "daemon/config/schema.h"
#include "pipeline/segmentation/segmentation_params.h"

namespace vl::config {

void bindSegmentation(SectionSchema& s, segmentation::SegmentationParams& p);

} // namespace vl::config
