// notify_socket.cpp
#include "tests/support/notify_socket.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>

namespace vl::test {

NotifySocket::NotifySocket(std::filesystem::path path) : path_(std::move(path)) {
    std::filesystem::remove(path_);
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
}

NotifySocket::~NotifySocket() {
    if (fd_ >= 0)
        ::close(fd_);
    std::error_code ec;
    std::filesystem::remove(path_, ec);
}

const std::vector<std::string>& NotifySocket::messages() {
    char buf[4096];
    for (;;) {
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n <= 0)
            break;
        messages_.emplace_back(buf, static_cast<size_t>(n));
    }
    return messages_;
}

bool NotifySocket::received(const std::string& text) {
    for (const auto& m : messages())
        if (m.find(text) != std::string::npos)
            return true;
    return false;
}

} // namespace vl::test
