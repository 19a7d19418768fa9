// test_support.cpp
#include "tests/support/test_support.h"

#include <cstdlib>

namespace vl::test {

namespace fs = std::filesystem;

fs::path sharedDataDir() {
    if (const char* env = std::getenv("VEINLIGHT_DATA_DIR"); env && *env)
        return env;
    return VEINLIGHT_DATA_DIR_DEFAULT;
}

fs::path dataSet(const std::string& name) {
    std::error_code ec;
    const fs::path p = sharedDataDir() / name;
    return fs::is_directory(p, ec) ? p : fs::path();
}

fs::path sourceDir() {
    return VEINLIGHT_SOURCE_DIR;
}
fs::path binaryDir() {
    return VEINLIGHT_BINARY_DIR;
}

fs::path scratchDir(const std::string& name) {
    const fs::path dir = binaryDir() / "test-scratch" / name;
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::create_directories(dir);
    return dir;
}

std::vector<std::pair<std::string, std::string>> damagedCopies(const std::string& whole) {
    return {{"cut in half", whole.substr(0, whole.size() / 2)},
            {"a YAML list", "%YAML:1.0\n---\n- 1\n- 2\n"},
            {"emptied", ""}};
}

} // namespace vl::test
