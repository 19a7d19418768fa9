// config_schema.h - binds every field of Config to its TOML key.
#pragma once

#include "daemon/config/config.h"
#include "daemon/config/schema.h"

namespace vl::config {

// The schema whose keys write into `config` (which must outlive it).
Schema buildSchema(Config& config);

} // namespace vl::config
