// support_bundle.h - what `veinlight support-bundle` collects, callable in-process (tests).
//
// The bundle is one .tar.gz with a single top folder veinlight-support-<host>-<UTC time>/:
//   MANIFEST.txt            every entry with its size, and what was missing or left out, why
//   versions.txt            veinlight, kernel, C library, compiler, the linked libraries
//   opencv-build-info.txt   OpenCV's build options (SIMD: NEON / SSE / AVX found at run time)
//   config/<name>           the configuration file, and check.txt: the strict check's verdict
//   calibration/<name>      the file pipeline.calibration names
//   state/...               the state directory: status.json (the status and the metrics of
//                           the last period), and whatever captures and frames it holds,
//                           images limited to the newest framesPerDir of each folder
//   frames/display/...      the png display's folder, when it lies outside the state directory
//   logs/...                the log directory (veinlightd.log and its rotated files)
//   system/...              journalctl and systemctl for the unit, package versions, device
//                           nodes and their permissions (when `system` is set)
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/base/expected.h"

namespace vl::cli {

struct SupportBundleOptions {
    std::filesystem::path out; // the .tar.gz to write
    std::filesystem::path config = "/etc/veinlight/veinlight.toml";
    // Default: the config's metrics.state_dir and log.dir (or the device defaults when the
    // config cannot be read - a broken config is a reason to pull a bundle).
    std::optional<std::filesystem::path> stateDir;
    std::optional<std::filesystem::path> logDir;
    int framesPerDir = 10;
    bool system = true; // run journalctl, systemctl, dpkg-query, ls /dev
};

struct SupportBundleReport {
    std::string root;                 // the archive's top folder
    std::vector<std::string> entries; // paths inside the archive, below root
    std::vector<std::string> notes;   // what was missing or left out, and why
    uint64_t bytes = 0;               // size of the written .tar.gz
};

// Collects and writes the bundle. Missing sources are notes, not errors; errors are a bad
// --out (its folder missing) or a failed write, and name the file.
Expected<SupportBundleReport> writeSupportBundle(const SupportBundleOptions& options);

} // namespace vl::cli
