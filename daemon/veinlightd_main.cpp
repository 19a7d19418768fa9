// veinlightd_main.cpp - the service: `veinlightd [--config FILE] [--set section.key=value]...`
// and `veinlightd --check-config FILE`.
#include <cstdio>
#include <pthread.h>
#include <signal.h>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "daemon/cli/arg_parser.h"
#include "daemon/config/config_loader.h"
#include "daemon/logging/logging.h"
#include "daemon/service/service.h"

namespace {

constexpr const char* kDefaultConfig = "/etc/veinlight/veinlight.toml";

int checkConfig(const std::string& path, const std::vector<vl::config::Override>& overrides) {
    const vl::config::LoadReport r = vl::config::loadConfig(path, overrides);
    for (const std::string& e : r.errors)
        std::fprintf(stderr, "%s\n", e.c_str());
    if (!r.ok()) {
        std::fprintf(stderr, "%s: %zu error%s\n", path.c_str(), r.errors.size(),
                     r.errors.size() == 1 ? "" : "s");
        return 2;
    }
    std::printf("%s: ok\n", path.c_str());
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    vl::service::blockServiceSignals();
    vl::cli::ArgParser parser(
        "veinlightd [--config FILE] [--set section.key=value ...] | --check-config FILE",
        "The veinlight service: captures the two NIR cameras, finds the veins and projects\n"
        "them onto the hand. SIGHUP reloads the config, SIGTERM stops.");
    parser.option("config", std::string("configuration file (default ") + kDefaultConfig + ")")
        .repeated("set", "override one key, e.g. --set display.dir=/tmp/frames")
        .option("check-config", "check FILE, print its errors, exit 0 if valid and 2 if not")
        .flag("version", "print the version");
    auto args = parser.parse(argc, argv);
    if (!args) {
        std::fprintf(stderr, "veinlightd: %s\n", args.error().message.c_str());
        return 2;
    }
    if (args->helpRequested()) {
        std::fputs(parser.help().c_str(), stdout);
        return 0;
    }
    if (args->has("version")) {
        std::printf("veinlightd %s\n", VEINLIGHT_VERSION);
        return 0;
    }
    std::vector<vl::config::Override> overrides;
    for (const std::string& s : args->all("set")) {
        auto o = vl::config::parseOverride(s);
        if (!o) {
            std::fprintf(stderr, "veinlightd: %s\n", o.error().message.c_str());
            return 2;
        }
        overrides.push_back(*o);
    }
    if (auto file = args->get("check-config"))
        return checkConfig(*file, overrides);

    const std::string path = args->get("config", kDefaultConfig);
    const vl::config::LoadReport r = vl::config::loadConfig(path, overrides);
    if (!r.ok()) {
        for (const std::string& e : r.errors)
            std::fprintf(stderr, "%s\n", e.c_str());
        std::fprintf(stderr, "veinlightd: %s: not started, fix the errors above\n", path.c_str());
        return 2;
    }
    const std::string warning = vl::logging::setUp(r.config.log);
    int status = 0;
    {
        vl::service::Service service(path, overrides, r.config);
        if (!warning.empty())
            spdlog::warn("{}", warning);
        status = service.run();
    }
    vl::logging::shutDown();
    return status;
}
