// notify_socket.h - a fake systemd notify socket: binds NOTIFY_SOCKET's datagram socket and
// collects what the service sends (READY=1, STATUS=..., WATCHDOG=1, ...).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace vl::test {

class NotifySocket {
public:
    explicit NotifySocket(std::filesystem::path path);
    ~NotifySocket();
    NotifySocket(const NotifySocket&) = delete;
    NotifySocket& operator=(const NotifySocket&) = delete;

    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    // Every message received so far (reads what is pending).
    const std::vector<std::string>& messages();
    // Whether some message contains `text` (reads what is pending).
    bool received(const std::string& text);

private:
    std::filesystem::path path_;
    int fd_ = -1;
    std::vector<std::string> messages_;
};

} // namespace vl::test
