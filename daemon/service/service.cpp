// service.cpp
#include "daemon/service/service.h"

#include <cstdlib>
#include <filesystem>
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include "daemon/logging/logging.h"
#include "hal/io/atomic_file.h"

namespace vl::service {

namespace {
sigset_t serviceSignals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGHUP);
    return set;
}
} // namespace

void blockServiceSignals() {
    const sigset_t set = serviceSignals();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

Service::Service(std::string configPath, std::vector<config::Override> overrides,
                 config::Config config)
    : configPath_(std::move(configPath))
    , overrides_(std::move(overrides))
    , config_(std::move(config))
    , clock_(hal::MonotonicClock::instance())
    , reporter_(idleMetrics_) {
    blockServiceSignals(); // in case main() did not (tests)
    const sigset_t set = serviceSignals();
    signalFd_ = ::signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
}

Service::~Service() {
    if (signalFd_ >= 0)
        ::close(signalFd_);
}

void Service::tryStartRuntime(int64_t now) {
    auto rt = Runtime::create(config_, clock_);
    if (!rt) {
        problem_ = rt.error().message;
        spdlog::error("cannot start: {} (retrying in {} s)", problem_,
                      retryBackoffNs_ / 1'000'000'000);
        notifier_.status("waiting: " + problem_);
        nextRetryNs_ = now + retryBackoffNs_;
        retryBackoffNs_ = std::min<int64_t>(retryBackoffNs_ * 2, 30'000'000'000);
        return;
    }
    runtime_ = std::move(*rt);
    retryBackoffNs_ = 1'000'000'000;
    const Backends& b = runtime_->backends();
    problem_ = b.calibrated ? "" : b.calibrationProblem;
    spdlog::info("running: cameras {} | {}; display {}; gpio {}; pipeline {}", b.left->describe(),
                 b.right->describe(), b.display->describe(), b.gpio ? b.gpio->describe() : "none",
                 runtime_->pipelineName());
    reporter_.reset(runtime_->metrics());
    runtime_->start();
}

bool Service::framesFlowing(int64_t now) const {
    if (!runtime_)
        return false;
    const int64_t lastPair = runtime_->control().lastPairNs.load();
    return lastPair > 0 && now - lastPair < 2 * hal::kNsPerS;
}

void Service::writeStatus(const MetricsSnapshot& s) {
    std::error_code ec;
    std::filesystem::create_directories(config_.metrics.stateDir, ec);
    const std::string json =
        MetricsReporter::statusJson(s, runtime_ ? runtime_->pipelineName() : "none", problem_);
    if (auto st = io::writeFileAtomically(
            std::filesystem::path(config_.metrics.stateDir) / "status.json", json);
        !st)
        spdlog::warn("metrics.state_dir: {}", st.error().message);
}

void Service::tick(int64_t now) {
    if (!runtime_ && now >= nextRetryNs_)
        tryStartRuntime(now);

    // READY=1 once frames go all the way through: the worker has a pair and the projector has
    // been refreshed since.
    if (!ready_ && runtime_ && framesFlowing(now) && runtime_->metrics().refreshes.load() > 0) {
        ready_ = true;
        notifier_.ready();
        spdlog::info("ready: frames flowing from both cameras to the projector");
    }

    // The watchdog is kicked while frames flow, or while the service is knowingly waiting for a
    // device (it retries and says so); a pipeline that silently stopped is not kicked, so
    // systemd restarts it.
    if (notifier_.watchdogUs() > 0 && now >= nextWatchdogNs_) {
        const bool camerasRecovering = runtime_ && (!runtime_->metrics().camera[0].healthy.load() ||
                                                    !runtime_->metrics().camera[1].healthy.load());
        if (framesFlowing(now) || !runtime_ || camerasRecovering)
            notifier_.watchdog();
        nextWatchdogNs_ = now + static_cast<int64_t>(notifier_.watchdogUs()) * 500;
    }

    if (now >= nextMetricsNs_) {
        const double interval = lastMetricsNs_ ? static_cast<double>(now - lastMetricsNs_) * 1e-9
                                               : config_.metrics.intervalS;
        lastMetricsNs_ = now;
        nextMetricsNs_ = now + static_cast<int64_t>(config_.metrics.intervalS * 1e9);
        const MetricsSnapshot s = reporter_.sample(interval);
        spdlog::info("{}", MetricsReporter::logLine(s));
        notifier_.status(problem_.empty() ? MetricsReporter::statusLine(s)
                                          : MetricsReporter::statusLine(s) + "; " + problem_);
        writeStatus(s);
    }
}

void Service::reload() {
    notifier_.reloading();
    spdlog::info("reload: reading {}", configPath_);
    const config::LoadReport report = config::loadConfig(configPath_, overrides_);
    if (!report.ok()) {
        for (const std::string& e : report.errors)
            spdlog::error("reload: {}", e);
        spdlog::error("reload rejected ({} errors); the running configuration stays in force",
                      report.errors.size());
        notifier_.ready();
        return;
    }
    const config::Config next = report.config;
    if (next == config_) {
        spdlog::info("reload: no change");
    } else if (runtime_ && Runtime::isHotChange(config_, next)) {
        runtime_->applyHot(next);
        logging::setLevel(next.log.level);
        spdlog::info("reload: applied without restarting the pipeline");
    } else {
        spdlog::info("reload: device or pipeline settings changed, restarting the pipeline");
        if (runtime_) {
            runtime_->stop();
            runtime_.reset();
        }
        logging::setLevel(next.log.level);
        config_ = next;
        reporter_.reset(idleMetrics_);
        nextRetryNs_ = 0;
        retryBackoffNs_ = 1'000'000'000;
    }
    config_ = next;
    nextMetricsNs_ = std::min(
        nextMetricsNs_, clock_.nowNs() + static_cast<int64_t>(config_.metrics.intervalS * 1e9));
    notifier_.ready();
}

int Service::run() {
    if (signalFd_ < 0) {
        spdlog::critical("cannot create the signal descriptor");
        return 1;
    }
    spdlog::info("veinlightd starting with {}",
                 configPath_.empty() ? "built-in defaults" : configPath_);
    const int64_t start = clock_.nowNs();
    nextMetricsNs_ = start + static_cast<int64_t>(config_.metrics.intervalS * 1e9);
    lastMetricsNs_ = start;
    tryStartRuntime(start);

    bool stop = false;
    while (!stop) {
        pollfd pfd{signalFd_, POLLIN, 0};
        ::poll(&pfd, 1, 50);
        if (pfd.revents & POLLIN) {
            signalfd_siginfo info{};
            while (::read(signalFd_, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
                if (info.ssi_signo == SIGHUP) {
                    reload();
                } else {
                    spdlog::info("signal {}: stopping",
                                 info.ssi_signo == SIGTERM ? "SIGTERM" : "SIGINT");
                    stop = true;
                }
            }
        }
        if (!stop)
            tick(clock_.nowNs());
    }
    notifier_.stopping();
    if (runtime_) {
        const MetricsSnapshot s =
            reporter_.sample(static_cast<double>(clock_.nowNs() - lastMetricsNs_) * 1e-9);
        runtime_->stop(); // blanks the projector and switches the LEDs off
        spdlog::info("{}", MetricsReporter::logLine(s));
        writeStatus(s);
        if (runtime_->hasAbandonedWork()) {
            // A decode is still running on the runtime's memory: leave without destroying it
            // (everything on disk is complete, files are written atomically).
            spdlog::info("veinlightd stopped");
            logging::shutDown();
            std::_Exit(0);
        }
        runtime_.reset();
    }
    spdlog::info("veinlightd stopped");
    return 0;
}

} // namespace vl::service
