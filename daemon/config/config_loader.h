// config_loader.h - reading veinlight.toml strictly, with command-line overrides.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "daemon/config/config.h"
#include "pipeline/base/expected.h"

namespace vl::config {

// "--set section.key=value"
struct Override {
    std::string section;
    std::string key;
    std::string value;
};
Expected<Override> parseOverride(std::string_view text);

// Every problem found, each one line "FILE:LINE:COLUMN: section.key: what is wrong".
struct LoadReport {
    Config config;
    std::vector<std::string> errors;
    [[nodiscard]] bool ok() const { return errors.empty(); }
};

// Parses `path` over the built-in defaults, then applies the overrides in order.
LoadReport loadConfig(const std::string& path, const std::vector<Override>& overrides = {});
// Same from TOML text (tests, and --check-config on stdin one day); `path` names it in errors.
LoadReport loadConfigText(std::string_view text, const std::string& path,
                          const std::vector<Override>& overrides = {});

// The effective configuration as TOML (for the log and the support bundle).
std::string formatConfig(const Config& config);

} // namespace vl::config
