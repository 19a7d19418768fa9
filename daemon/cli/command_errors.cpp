// command_errors.cpp - how every subcommand reports a failure (in the CLI library, so that
// tests can run commands in-process).
#include <cstdio>

#include "daemon/cli/commands.h"

namespace vl::cli {

int fail(std::string_view command, const Error& error) {
    std::fprintf(stderr, "veinlight %.*s: %s\n", static_cast<int>(command.size()), command.data(),
                 error.message.c_str());
    return error.exitStatus();
}

} // namespace vl::cli
