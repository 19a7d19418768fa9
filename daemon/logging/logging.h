// logging.h - spdlog set-up for veinlightd: asynchronous (frame threads never block on a sink),
// to journald when run by systemd or to stderr otherwise, and always to size-rotated files
// under log.dir for the service engineer.
#pragma once

#include <string>

#include "daemon/config/config.h"
#include "pipeline/base/expected.h"

namespace vl::logging {

// Replaces the default logger. A log.dir that cannot be created is reported in the returned
// warning (the daemon keeps logging to the journal or stderr) rather than failing the start.
// Returns the warning text, empty if all sinks came up.
std::string setUp(const config::LogConfig& config);
// Applies a new level (on reload).
void setLevel(const std::string& level);
// Flushes and stops the logging thread (at exit).
void shutDown();
// Whether systemd started this process (journald is the right place for its output).
bool startedBySystemd();

} // namespace vl::logging
