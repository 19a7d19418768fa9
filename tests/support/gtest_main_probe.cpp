// gtest_main_probe.cpp - not a test: the binary gtest_main_test runs to see how our main()
// reports a suite whose SetUpTestSuite fails, and a test that skips itself.
#include <gtest/gtest.h>

namespace {

class SetUpFails : public testing::Test {
protected:
    static void SetUpTestSuite() { FAIL() << "the set-up of this suite fails on purpose"; }
};

TEST_F(SetUpFails, WouldPass) {
    SUCCEED();
}

TEST(SkipsItself, Skipped) {
    GTEST_SKIP() << "a real skip";
}

TEST(Passes, Passed) {
    SUCCEED();
}

} // namespace
