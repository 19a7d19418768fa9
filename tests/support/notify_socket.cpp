// notify_socket.cpp
#include "tests/support/notify_socket.h"

#include <cstring>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace vl::test {

NotifySocket::NotifySocket(std::filesystem::path path)
    : path_(std::move(path)) {
    std::filesystem::remove(path_);
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    thread_ = std::thread([this] { drain(); });
}

NotifySocket::~NotifySocket() {
    stop_ = true;
    thread_.join();
    if (fd_ >= 0)
        ::close(fd_);
    std::error_code ec;
    std::filesystem::remove(path_, ec);
}

void NotifySocket::drain() {
    char buf[4096];
    while (!stop_) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 20) <= 0)
            continue;
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n > 0) {
            std::lock_guard lock(mutex_);
            messages_.emplace_back(buf, static_cast<size_t>(n));
        }
    }
}

std::vector<std::string> NotifySocket::messages() {
    std::lock_guard lock(mutex_);
    return messages_;
}

bool NotifySocket::received(const std::string& text) {
    for (const auto& m : messages())
        if (m.find(text) != std::string::npos)
            return true;
    return false;
}

} // namespace vl::test
