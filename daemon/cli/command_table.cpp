// command_table.cpp - the list of `veinlight` subcommands. Add a command by writing
// <name>_command.cpp with an `int run<Name>(int, char**)` and adding one line here.
#include <array>

#include "daemon/cli/commands.h"

namespace vl::cli {

int runStatus(int argc, char** argv);
int runSegment(int argc, char** argv);
int runSimulate(int argc, char** argv);
int runProcess(int argc, char** argv);

namespace {
constexpr std::array kCommands{
    Command{"status", "print the running daemon's mode, rates and faults", runStatus},
    Command{"segment", "segment the veins of one image: mask, soft map, centrelines", runSegment},
    Command{"simulate", "render a simulated capture directory with ground truth", runSimulate},
    Command{"process", "run the pipeline on a capture directory (skin.ply, ...)", runProcess},
};
} // namespace

std::span<const Command> commands() { return kCommands; }

} // namespace vl::cli
