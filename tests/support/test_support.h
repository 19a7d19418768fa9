// test_support.h - where tests find the shared real data, the source tree and the built
// binaries, a scratch directory per test, and waiting for something another thread does.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace vl::test {

// ../shared/data (or $VEINLIGHT_DATA_DIR); empty if it does not exist.
std::filesystem::path sharedDataDir();
// The data set `name` under sharedDataDir(), or empty if absent.
std::filesystem::path dataSet(const std::string& name);
std::filesystem::path sourceDir();
std::filesystem::path binaryDir();
// A fresh empty directory for this test under the build tree, removed at the next run.
std::filesystem::path scratchDir(const std::string& name);

// Damaged versions of a file's bytes, each as (what happened, bytes): a copy that broke off
// halfway, a wrong file under its name (a YAML list), an emptied file.
std::vector<std::pair<std::string, std::string>> damagedCopies(const std::string& whole);

// Calls `condition` every `poll` until it holds or `timeout` has passed; whether it held. It is
// not called again once true (it may be an action, like a submit()).
template <typename Condition>
bool eventually(Condition&& condition, std::chrono::milliseconds timeout,
                std::chrono::milliseconds poll = std::chrono::milliseconds(1)) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
        if (condition())
            return true;
        if (std::chrono::steady_clock::now() >= until)
            return false;
        std::this_thread::sleep_for(poll);
    }
}

} // namespace vl::test

// Skips the test, saying why, when a shared data set is absent.
#define VL_REQUIRE_DATA(var, name)                                                                 \
    const std::filesystem::path var = ::vl::test::dataSet(name);                                   \
    if (var.empty())                                                                               \
    GTEST_SKIP() << "shared data set '" << (name) << "' not found under "                          \
                 << ::vl::test::sharedDataDir().string()                                           \
                 << " (set VEINLIGHT_DATA_DIR to the folder holding it)"
