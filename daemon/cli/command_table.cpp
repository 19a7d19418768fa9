// command_table.cpp - the list of `veinlight` subcommands. Add a command by writing
// <name>_command.cpp with an `int run<Name>(int, char**)` and adding one line here.
#include <array>

#include "daemon/cli/commands.h"

namespace vl::cli {

int runSupportBundle(int argc, char** argv);
int runStatus(int argc, char** argv);

namespace {
constexpr std::array kCommands{
    Command{"support-bundle",
            "write logs, status, config, calibration, versions, frames to a .tar.gz",
            runSupportBundle},
    Command{"status", "print the running daemon's mode, rates and faults", runStatus},
};
} // namespace

std::span<const Command> commands() {
    return kCommands;
}

} // namespace vl::cli
