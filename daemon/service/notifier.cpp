// notifier.cpp
#include "daemon/service/notifier.h"

#include <systemd/sd-daemon.h>

namespace vl::service {

Notifier::Notifier() {
    uint64_t usec = 0;
    if (sd_watchdog_enabled(0, &usec) > 0)
        watchdogUs_ = usec;
}

void Notifier::send(const std::string& message) {
    sd_notify(0, message.c_str());
}
void Notifier::ready() {
    send("READY=1");
}
void Notifier::reloading() {
    send("RELOADING=1");
}
void Notifier::stopping() {
    send("STOPPING=1");
}
void Notifier::status(const std::string& text) {
    send("STATUS=" + text);
}
void Notifier::watchdog() {
    send("WATCHDOG=1");
}

} // namespace vl::service
