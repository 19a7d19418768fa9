// cli_runner.cpp
#include "tests/calibration/cli_runner.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/support/test_support.h"

namespace vl::test {

namespace {

std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s)
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

} // namespace

CliResult runVeinlight(const std::vector<std::string>& args) {
    static int counter = 0;
    const std::filesystem::path dir = binaryDir() / "test-scratch" / "cli-runner";
    std::filesystem::create_directories(dir);
    const std::string stem = std::to_string(::getpid()) + "_" + std::to_string(counter++);
    const auto outFile = dir / (stem + ".out"), errFile = dir / (stem + ".err");
    std::string cmd = quote((binaryDir() / "daemon" / "veinlight").string());
    for (const std::string& a : args)
        cmd += " " + quote(a);
    cmd += " >" + quote(outFile.string()) + " 2>" + quote(errFile.string());
    const int rc = std::system(cmd.c_str());
    CliResult r;
    r.exitStatus = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = slurp(outFile);
    r.err = slurp(errFile);
    std::filesystem::remove(outFile);
    std::filesystem::remove(errFile);
    return r;
}

std::string lastLine(const std::string& text) {
    size_t end = text.find_last_not_of('\n');
    if (end == std::string::npos)
        return {};
    const size_t start = text.rfind('\n', end);
    return text.substr(start == std::string::npos ? 0 : start + 1,
                       end - (start == std::string::npos ? 0 : start + 1) + 1);
}

} // namespace vl::test
