// status_command.cpp - `veinlight status`: the running daemon's status file, readable.
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "daemon/cli/arg_parser.h"
#include "daemon/cli/commands.h"

namespace vl::cli {

int runStatus(int argc, char** argv) {
    ArgParser parser(
        "veinlight status [--state-dir DIR] [--json]",
        "Prints the mode, frame rates, latencies and faults of the running veinlightd,\n"
        "from the status file it rewrites every metrics period.");
    parser.option("state-dir", "the daemon's state directory (default /var/lib/veinlight)")
        .flag("json", "print the raw status JSON");
    int status = 0;
    const auto args = parseCommandArgs(parser, "status", argc, argv, status);
    if (!args)
        return status;
    const std::string path = args->get("state-dir", "/var/lib/veinlight") + "/status.json";
    std::ifstream in(path);
    if (!in)
        return fail("status", Error::failed(path + ": cannot open (is veinlightd running?)"));
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
    if (j.is_discarded() || !j.is_object())
        return fail("status", Error::failed(path + ": not a valid status file"));
    if (args->has("json")) {
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    for (const auto& [key, value] : j.items())
        std::printf("%-28s %s\n", key.c_str(),
                    value.is_string() ? value.get<std::string>().c_str() : value.dump().c_str());
    return 0;
}

} // namespace vl::cli
