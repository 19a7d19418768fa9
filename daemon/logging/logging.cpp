// logging.cpp
#include "daemon/logging/logging.h"

#include <cstdlib>
#include <filesystem>
#include <vector>

#include <spdlog/async.h>
#include <spdlog/sinks/rotating_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>

namespace vl::logging {

bool startedBySystemd() {
    return std::getenv("INVOCATION_ID") != nullptr || std::getenv("JOURNAL_STREAM") != nullptr;
}

std::string setUp(const config::LogConfig& cfg) {
    std::vector<spdlog::sink_ptr> sinks;
    std::string warning;
    const bool journal = cfg.journal == "on" || (cfg.journal == "auto" && startedBySystemd());
    if (journal)
        sinks.push_back(std::make_shared<spdlog::sinks::systemd_sink_mt>("veinlightd"));
    else
        sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());

    std::error_code ec;
    std::filesystem::create_directories(cfg.dir, ec);
    try {
        sinks.push_back(std::make_shared<spdlog::sinks::rotating_file_sink_mt>(
            (std::filesystem::path(cfg.dir) / "veinlightd.log").string(),
            static_cast<size_t>(cfg.fileMaxMb) * 1024 * 1024, static_cast<size_t>(cfg.fileCount)));
    } catch (const spdlog::spdlog_ex& e) {
        warning = "log.dir " + cfg.dir + ": cannot write log files (" + e.what() +
                  "); logging to " + (journal ? "the journal" : "stderr") + " only";
    }

    // 8192 queued messages; when full the oldest is overwritten, so a flood of log lines can
    // never stall a frame thread.
    if (!spdlog::thread_pool())
        spdlog::init_thread_pool(8192, 1);
    auto logger = std::make_shared<spdlog::async_logger>(
        "veinlightd", sinks.begin(), sinks.end(), spdlog::thread_pool(),
        spdlog::async_overflow_policy::overrun_oldest);
    logger->set_pattern(journal ? "%v" : "%Y-%m-%d %H:%M:%S.%e %^%-5l%$ [%t] %v");
    logger->set_level(spdlog::level::from_str(cfg.level));
    logger->flush_on(spdlog::level::warn);
    spdlog::set_default_logger(logger);
    spdlog::flush_every(std::chrono::seconds(2));
    return warning;
}

void setLevel(const std::string& level) {
    spdlog::set_level(spdlog::level::from_str(level));
}

void shutDown() {
    spdlog::default_logger()->flush();
    spdlog::shutdown();
}

} // namespace vl::logging
