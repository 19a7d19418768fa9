// gtest_main.cpp - the main() of every test binary: gtest's own, plus one listener.
//
// ctest runs each test in a process of its own and counts it as skipped when the output has
// "[  SKIPPED ]" (gtest_discover_tests sets that pattern, and ctest adds, never replaces,
// skip patterns). gtest skips every test of a suite whose SetUpTestSuite failed - the process
// exits 1, but its output says "[  SKIPPED ]", so ctest reported a skip and CI stayed green.
// The listener turns each of those tests into a failure that points at the set-up.
#include <memory>

#include <gtest/gtest.h>

namespace {

class FailedSuiteSetUpFailsItsTests : public testing::EmptyTestEventListener {
    void OnTestStart(const testing::TestInfo&) override {
        // During a test that runs, the suite's own result holds the set-up's failures only; a
        // failed set-up means this test is being skipped without running.
        const testing::TestSuite* suite = testing::UnitTest::GetInstance()->current_test_suite();
        if (suite && suite->ad_hoc_test_result().Failed())
            ADD_FAILURE() << "not run: SetUpTestSuite of " << suite->name()
                          << " failed (see above)";
    }
};

} // namespace

int main(int argc, char** argv) {
    testing::InitGoogleTest(&argc, argv);
    // Owned by gtest's listener list from here on.
    testing::UnitTest::GetInstance()->listeners().Append(
        std::make_unique<FailedSuiteSetUpFailsItsTests>().release());
    return RUN_ALL_TESTS();
}
