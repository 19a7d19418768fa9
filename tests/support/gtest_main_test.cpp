// The test binaries' main(): a suite whose SetUpTestSuite fails makes its tests fail (ctest
// counts any "[  SKIPPED ]" in the output as a skip, whatever the exit status), while a test
// that skips itself still reads as skipped and a passing one as passed.
#include <gtest/gtest.h>

#include "tests/support/process.h"
#include "tests/support/test_support.h"

namespace vl::test {
namespace {

RunResult runProbe(const std::string& filter) {
    return runProcess(
        {(binaryDir() / "tests" / "gtest_main_probe").string(), "--gtest_filter=" + filter},
        scratchDir("gtest_main_probe_" + filter.substr(0, filter.find('.'))));
}

TEST(GtestMain, AFailedSuiteSetUpFailsItsTestsAndIsNotReportedAsASkip) {
    const RunResult r = runProbe("SetUpFails.*");
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(r.out.find("[  SKIPPED ]"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("[  FAILED  ] SetUpFails.WouldPass"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("not run: SetUpTestSuite of SetUpFails failed"), std::string::npos)
        << r.out;
}

TEST(GtestMain, ARealSkipStillReadsAsASkipAndAPassAsAPass) {
    const RunResult skipped = runProbe("SkipsItself.*");
    EXPECT_EQ(skipped.status, 0);
    EXPECT_NE(skipped.out.find("[  SKIPPED ] SkipsItself.Skipped"), std::string::npos)
        << skipped.out;
    const RunResult passed = runProbe("Passes.*");
    EXPECT_EQ(passed.status, 0);
    EXPECT_NE(passed.out.find("[       OK ] Passes.Passed"), std::string::npos) << passed.out;
    EXPECT_EQ(passed.out.find("[  SKIPPED ]"), std::string::npos) << passed.out;
}

} // namespace
} // namespace vl::test
