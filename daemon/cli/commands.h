// commands.h - the subcommands of the `veinlight` CLI. Each lives in its own
// <name>_command.cpp and is listed once in command_table.cpp.
//
// A command gets argv with argv[0] = its name and returns the process exit status:
// 0 success, 1 failed, 2 bad input. It prints one-line errors naming the file and the problem.
#pragma once

#include <optional>
#include <span>
#include <string_view>

#include "daemon/cli/arg_parser.h"
#include "pipeline/base/expected.h"

namespace vl::cli {

struct Command {
    std::string_view name;
    std::string_view summary;
    int (*run)(int argc, char** argv);
};

std::span<const Command> commands();

// Prints "veinlight <command>: <message>" to stderr and returns the exit status for it.
int fail(std::string_view command, const Error& error);

// The command's arguments, or nullopt when the command is over with `exitStatus`: 2 after the
// parse error was printed (through fail()), 0 after --help printed the help.
std::optional<ParsedArgs> parseCommandArgs(const ArgParser& parser, std::string_view command,
                                           int argc, char** argv, int& exitStatus);

} // namespace vl::cli
