// command_errors.cpp - how every subcommand reports a failure and reads its arguments (in the
// CLI library, so that tests can run commands in-process).
#include <cstdio>

#include "daemon/cli/commands.h"

namespace vl::cli {

int fail(std::string_view command, const Error& error) {
    std::fprintf(stderr, "veinlight %.*s: %s\n", static_cast<int>(command.size()), command.data(),
                 error.message.c_str());
    return error.exitStatus();
}

std::optional<ParsedArgs> parseCommandArgs(const ArgParser& parser, std::string_view command,
                                           int argc, char** argv, int& exitStatus) {
    auto args = parser.parse(argc, argv);
    if (!args) {
        exitStatus = fail(command, args.error());
        return std::nullopt;
    }
    if (args->helpRequested()) {
        std::fputs(parser.help().c_str(), stdout);
        exitStatus = 0;
        return std::nullopt;
    }
    return std::move(*args);
}

} // namespace vl::cli
