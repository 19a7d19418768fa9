// notifier.h - the service's side of systemd's notify protocol (sd_notify(3)).
//
// Without NOTIFY_SOCKET (not started by systemd) every call is a cheap no-op.
#pragma once

#include <cstdint>
#include <string>

namespace vl::service {

class Notifier {
public:
    Notifier();
    void ready();
    void reloading();
    void stopping();
    void status(const std::string& text);
    void watchdog();
    // WatchdogSec= of the unit in microseconds, 0 when the watchdog is off.
    [[nodiscard]] uint64_t watchdogUs() const { return watchdogUs_; }

private:
    void send(const std::string& message);
    uint64_t watchdogUs_ = 0;
};

} // namespace vl::service
