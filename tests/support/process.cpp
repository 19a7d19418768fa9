// process.cpp
#include "tests/support/process.h"

#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <signal.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace vl::test {

std::string readFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv,
                           const std::filesystem::path& outputDir,
                           const std::map<std::string, std::string>& env) {
    static int counter = 0;
    const std::string stem = std::to_string(::getpid()) + "-" + std::to_string(counter++);
    out_ = outputDir / ("child-" + stem + ".out");
    err_ = outputDir / ("child-" + stem + ".err");
    std::vector<char*> args;
    for (const auto& a : argv)
        args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
        // Signals blocked in the test's threads must not stay blocked in the child.
        sigset_t none;
        sigemptyset(&none);
        sigprocmask(SIG_SETMASK, &none, nullptr);
        for (const auto& [k, v] : env)
            ::setenv(k.c_str(), v.c_str(), 1);
        const int o = ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int e = ::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(o, 1);
        ::dup2(e, 2);
        ::execv(args[0], args.data());
        ::_exit(127);
    }
}

ChildProcess::~ChildProcess() {
    if (pid_ > 0 && !status_) {
        ::kill(pid_, SIGKILL);
        int st = 0;
        ::waitpid(pid_, &st, 0);
    }
}

void ChildProcess::signal(int sig) const {
    ::kill(pid_, sig);
}

bool ChildProcess::running() {
    if (status_)
        return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        return false;
    }
    return true;
}

std::optional<int> ChildProcess::wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (running()) {
        if (std::chrono::steady_clock::now() > end) {
            ::kill(pid_, SIGKILL);
            int st = 0;
            ::waitpid(pid_, &st, 0);
            status_ = 137;
            return std::nullopt;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return status_;
}

std::string ChildProcess::stdoutText() const {
    return readFile(out_);
}
std::string ChildProcess::stderrText() const {
    return readFile(err_);
}

RunResult runProcess(const std::vector<std::string>& argv, const std::filesystem::path& dir) {
    ChildProcess p(argv, dir);
    RunResult r;
    auto st = p.wait(std::chrono::seconds(120));
    r.status = st.value_or(-1);
    r.out = p.stdoutText();
    r.err = p.stderrText();
    return r;
}

} // namespace vl::test
