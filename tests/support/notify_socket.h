// notify_socket.h - a fake systemd notify socket: binds NOTIFY_SOCKET's datagram socket and
// collects what the service sends (READY=1, STATUS=..., WATCHDOG=1, ...).
//
// A thread drains the socket all the time, as systemd does: a unix datagram socket queues only
// a few messages, and a service's sd_notify() blocks when the queue is full.
#pragma once

#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace vl::test {

class NotifySocket {
public:
    explicit NotifySocket(std::filesystem::path path);
    ~NotifySocket();
    NotifySocket(const NotifySocket&) = delete;
    NotifySocket& operator=(const NotifySocket&) = delete;

    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    // Every message received so far.
    std::vector<std::string> messages();
    // Whether some message contains `text`.
    bool received(const std::string& text);

private:
    void drain();
    std::filesystem::path path_;
    int fd_ = -1;
    std::mutex mutex_;
    std::vector<std::string> messages_;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

} // namespace vl::test
