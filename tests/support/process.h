// process.h - runs a program of ours as a child process for integration tests: output to
// files, signals, and a wait with timeout.
#pragma once

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace vl::test {

class ChildProcess {
public:
    // Starts `argv` with stdout/stderr redirected to files in `outputDir`; `env` is added to
    // the environment.
    ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& outputDir,
                 const std::map<std::string, std::string>& env = {});
    ~ChildProcess();
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    void signal(int sig) const;
    // The exit status, or nullopt if it did not exit within the timeout (it is then killed).
    std::optional<int> wait(std::chrono::milliseconds timeout);
    [[nodiscard]] bool running();
    [[nodiscard]] std::string stdoutText() const;
    [[nodiscard]] std::string stderrText() const;
    [[nodiscard]] pid_t pid() const { return pid_; }

private:
    pid_t pid_ = -1;
    std::filesystem::path out_, err_;
    std::optional<int> status_;
};

// Runs to completion (timeout 120 s) and returns {exit status, stdout, stderr}.
struct RunResult {
    int status = -1;
    std::string out, err;
};
RunResult runProcess(const std::vector<std::string>& argv, const std::filesystem::path& outputDir);

std::string readFile(const std::filesystem::path& path);

} // namespace vl::test
