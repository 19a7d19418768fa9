// cli_runner.h - runs the built `veinlight` binary as the engineer would, for CLI tests.
#pragma once

#include <string>
#include <vector>

namespace vl::test {

struct CliResult {
    int exitStatus = -1;
    std::string out; // standard output
    std::string err; // standard error
};

// Runs `veinlight <args...>` (each argument quoted for the shell) and captures its outputs.
CliResult runVeinlight(const std::vector<std::string>& args);

// The last non-empty line of a text.
std::string lastLine(const std::string& text);

} // namespace vl::test
