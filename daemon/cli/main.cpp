// main.cpp - `veinlight`, the engineer's CLI: one binary, one subcommand per task.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "daemon/cli/commands.h"

namespace vl::cli {

namespace {

void printUsage(FILE* out) {
    std::fprintf(out, "usage: veinlight <command> [options]   (veinlight <command> --help)\n\n");
    for (const Command& c : commands())
        std::fprintf(out, "  %-16.*s %.*s\n", static_cast<int>(c.name.size()), c.name.data(),
                     static_cast<int>(c.summary.size()), c.summary.data());
}

} // namespace
} // namespace vl::cli

int main(int argc, char** argv) {
    using namespace vl::cli;
    if (argc < 2) {
        printUsage(stderr);
        return 2;
    }
    const std::string name = argv[1];
    if (name == "--help" || name == "-h" || name == "help") {
        printUsage(stdout);
        return 0;
    }
    for (const Command& c : commands()) {
        if (c.name == name) {
            try {
                return c.run(argc - 1, argv + 1);
            } catch (const std::exception& e) {
                // Commands report errors as values; an exception here is a bug, but the
                // engineer still gets one line and a failure status rather than an abort.
                std::fprintf(stderr, "veinlight %s: internal error: %s\n", name.c_str(), e.what());
                return 1;
            }
        }
    }
    std::fprintf(stderr, "veinlight: unknown command \"%s\"\n", name.c_str());
    printUsage(stderr);
    return 2;
}
