// support_bundle_command.cpp - `veinlight support-bundle`: one .tar.gz with everything a
// service engineer needs from a device (logs, status and metrics, config, calibration,
// versions, the last frames), to pull over SSH. Contents: support_bundle.h.
#include <cstdio>

#include "daemon/cli/arg_parser.h"
#include "daemon/cli/commands.h"
#include "daemon/cli/support_bundle.h"

namespace vl::cli {

int runSupportBundle(int argc, char** argv) {
    ArgParser parser(
        "veinlight support-bundle --out FILE.tar.gz [--config FILE] [--state-dir DIR] "
        "[--log-dir DIR] [--frames N] [--no-system]",
        "Writes one archive with the logs, the status and metrics, the config, the calibration,\n"
        "the versions and the last captured frames, for the service engineer:\n"
        "  ssh root@device veinlight support-bundle --out /tmp/b.tar.gz && scp "
        "root@device:/tmp/b.tar.gz .\n"
        "Anything missing is listed in its MANIFEST.txt rather than failing the bundle.");
    parser.option("out", "the archive to write (written atomically)")
        .option("config", "the daemon's config (default /etc/veinlight/veinlight.toml)")
        .option("state-dir", "state directory (default: the config's metrics.state_dir)")
        .option("log-dir", "log directory (default: the config's log.dir)")
        .option("frames", "newest images to take from each frames folder (default 10)")
        .flag("no-system", "leave out journalctl, systemctl, package versions and /dev");
    int status = 0;
    const auto args = parseCommandArgs(parser, "support-bundle", argc, argv, status);
    if (!args)
        return status;
    auto frames = args->getInt("frames", 10, 0, 100000);
    if (!frames)
        return fail("support-bundle", frames.error());
    SupportBundleOptions options;
    options.out = args->get("out", "");
    options.config = args->get("config", options.config.string());
    if (auto dir = args->get("state-dir"))
        options.stateDir = *dir;
    if (auto dir = args->get("log-dir"))
        options.logDir = *dir;
    options.framesPerDir = *frames;
    options.system = !args->has("no-system");

    auto report = writeSupportBundle(options);
    if (!report)
        return fail("support-bundle", report.error());
    for (const std::string& n : report->notes)
        std::fprintf(stderr, "veinlight support-bundle: note: %s\n", n.c_str());
    std::printf("%s: %zu files, %llu bytes\n", options.out.c_str(), report->entries.size(),
                static_cast<unsigned long long>(report->bytes));
    return 0;
}

} // namespace vl::cli
