// service.h - veinlightd's main loop: signals, reloads, metrics, status and systemd.
//
// Runs on the main thread. SIGTERM/SIGINT stop it (projector blanked, logs flushed, exit 0);
// SIGHUP reloads the config file: a bad file is rejected with its errors logged and the
// running configuration stays in force; a good one is applied live where it can be and
// rebuilds the pipeline only when a device-level key changed. A device that cannot be opened
// is retried with back-off while the service stays up and says why in its status.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "daemon/config/config.h"
#include "daemon/config/config_loader.h"
#include "daemon/service/metrics_reporter.h"
#include "daemon/service/notifier.h"
#include "daemon/service/runtime.h"
#include "hal/core/clock.h"

namespace vl::service {

// Blocks SIGTERM, SIGINT and SIGHUP in the calling thread. Call it first in main(), before any
// thread exists (the logging thread included), so that every thread inherits the mask and the
// signals arrive only through the Service's signalfd.
void blockServiceSignals();

class Service {
public:
    Service(std::string configPath, std::vector<config::Override> overrides, config::Config config);
    ~Service();
    // Blocks until SIGTERM or SIGINT; returns the exit status.
    int run();

private:
    void tick(int64_t now);
    void reload();
    void tryStartRuntime(int64_t now);
    void writeStatus(const MetricsSnapshot& s);
    [[nodiscard]] bool framesFlowing(int64_t now) const;

    std::string configPath_;
    std::vector<config::Override> overrides_;
    config::Config config_;
    hal::MonotonicClock& clock_;
    Notifier notifier_;
    std::unique_ptr<Runtime> runtime_;
    RuntimeMetrics idleMetrics_; // reported while no runtime is up
    MetricsReporter reporter_;
    std::string problem_; // why the service is not projecting, for the status
    int64_t nextRetryNs_ = 0;
    int64_t retryBackoffNs_ = 1'000'000'000;
    int64_t nextMetricsNs_ = 0;
    int64_t lastMetricsNs_ = 0;
    int64_t nextWatchdogNs_ = 0;
    bool ready_ = false;
    int signalFd_ = -1;
};

} // namespace vl::service
