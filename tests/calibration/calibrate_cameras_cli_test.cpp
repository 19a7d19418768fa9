// `veinlight calibrate cameras` as a process: the figures on OpenCV's pairs, the outlier named,
// and bad input refused with exit status 2 and no calib file written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hal/io/calib_file.h"
#include "tests/calibration/cli_runner.h"
#include "tests/support/test_support.h"

namespace vl::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> camerasArgs(const fs::path& left, const fs::path& right,
                                     const fs::path& out) {
    return {"calibrate", "cameras", "--left",   left.string(), "--right", right.string(),
            "--board",   "9x6",     "--square", "1",           "--out",   out.string()};
}

TEST(CalibrateCamerasCli, ReproducesOpenCvsFiguresWithEveryView) {
    VL_REQUIRE_DATA(dir, "opencv_stereo");
    const fs::path out = scratchDir("cli-cameras-all") / "calib.yaml";
    auto args = camerasArgs(dir / "left*.jpg", dir / "right*.jpg", out);
    args.insert(args.end(), {"--keep-all", "--json"});
    const CliResult r = runVeinlight(args);
    ASSERT_EQ(r.exitStatus, 0) << r.err;
    const auto j = nlohmann::json::parse(lastLine(r.out));
    std::printf("%s\n", j.dump().c_str());
    EXPECT_NEAR(j["rms_left"].get<double>(), 0.4079, 0.02 * 0.4079);
    EXPECT_NEAR(j["rms_right"].get<double>(), 0.4578, 0.02 * 0.4578);
    EXPECT_NEAR(j["rms_stereo"].get<double>(), 0.4438, 0.02 * 0.4438);
    EXPECT_LE(j["epipolar_px"].get<double>(), 0.2);
    EXPECT_EQ(j["views_used"].get<int>(), 13);
    auto rig = io::readRig(out);
    ASSERT_TRUE(rig.ok()) << rig.error().message;
    EXPECT_NEAR(rig->baselineMm(), 3.34, 0.05);
    EXPECT_EQ(rig->left.dist.size(), 5u);
}

TEST(CalibrateCamerasCli, NamesTheOutlierPairAndLeavesItOut) {
    VL_REQUIRE_DATA(dir, "opencv_stereo");
    const fs::path out = scratchDir("cli-cameras-default") / "calib.yaml";
    auto args = camerasArgs(dir / "left*.jpg", dir / "right*.jpg", out);
    args.push_back("--json");
    const CliResult r = runVeinlight(args);
    ASSERT_EQ(r.exitStatus, 0) << r.err;
    std::printf("%s", r.out.c_str());
    EXPECT_NE(r.out.find("left02.jpg + right02.jpg"), std::string::npos);
    EXPECT_NE(r.out.find("outlier"), std::string::npos);
    const auto j = nlohmann::json::parse(lastLine(r.out));
    EXPECT_EQ(j["views_used"].get<int>(), 12);
    EXPECT_LE(j["epipolar_px"].get<double>(), 0.2);
    EXPECT_TRUE(fs::exists(out));
}

TEST(CalibrateCamerasCli, RationalModelWritesEightCoefficients) {
    VL_REQUIRE_DATA(dir, "opencv_stereo");
    const fs::path out = scratchDir("cli-cameras-rational") / "calib.yaml";
    auto args = camerasArgs(dir / "left*.jpg", dir / "right*.jpg", out);
    args.insert(args.end(), {"--model", "rational"});
    const CliResult r = runVeinlight(args);
    ASSERT_EQ(r.exitStatus, 0) << r.err;
    auto rig = io::readRig(out);
    ASSERT_TRUE(rig.ok()) << rig.error().message;
    EXPECT_EQ(rig->left.dist.size(), 8u);
}

// Copies pairs of the data set (by number) into a scratch folder, optionally resizing one image.
fs::path copyPairs(const fs::path& data, const std::string& name, const std::vector<int>& ids,
                   const std::string& shrink = "") {
    const fs::path dir = scratchDir(name);
    for (size_t k = 0; k < ids.size(); ++k)
        for (const char* side : {"left", "right"}) {
            char src[32], dst[32];
            std::snprintf(src, sizeof src, "%s%02d.jpg", side, ids[k]);
            std::snprintf(dst, sizeof dst, "%s%02zu.png", side, k);
            cv::Mat img = cv::imread((data / src).string(), cv::IMREAD_GRAYSCALE);
            if (shrink == dst)
                cv::resize(img, img, {320, 240});
            cv::imwrite((dir / dst).string(), img);
        }
    return dir;
}

struct BadCase {
    const char* what;
    std::vector<std::string> args;
    const char* mustName; // text the error must contain
};

TEST(CalibrateCamerasCli, RefusesBadInputWithStatus2AndWritesNothing) {
    VL_REQUIRE_DATA(data, "opencv_stereo");
    const fs::path out = scratchDir("cli-cameras-bad") / "calib.yaml";
    const fs::path two = copyPairs(data, "cli-bad-two", {1, 3});
    const fs::path sizes = copyPairs(data, "cli-bad-sizes", {1, 3, 4, 5}, "right02.png");
    const fs::path same = copyPairs(data, "cli-bad-same", {4, 4, 4, 4});
    const auto with = [&](const fs::path& d) {
        return camerasArgs(d / "left*.png", d / "right*.png", out);
    };
    std::vector<BadCase> cases = {
        {"no file matches", camerasArgs(data / "nothing*.jpg", data / "right*.jpg", out),
         "nothing*.jpg"},
        {"unequal counts", camerasArgs(data / "left0*.jpg", data / "right*.jpg", out), "pairs"},
        {"two pairs only", with(two), "at least 3"},
        {"sizes differ", with(sizes), "right02.png: size 320x240"},
        {"one pose four times", with(same), "degenerate poses"},
    };
    auto badBoard = with(two);
    badBoard[7] = "9x9";
    cases.push_back({"square grid", badBoard, "9x9"});
    auto badModel = with(two);
    badModel.insert(badModel.end(), {"--model", "fisheye"});
    cases.push_back({"unknown model", badModel, "fisheye"});
    auto noFolder = camerasArgs(data / "left*.jpg", data / "right*.jpg",
                                out.parent_path() / "no" / "calib.yaml");
    cases.push_back({"output folder missing", noFolder, "does not exist"});
    for (const BadCase& c : cases) {
        const CliResult r = runVeinlight(c.args);
        EXPECT_EQ(r.exitStatus, 2) << c.what << ": " << r.err;
        EXPECT_NE(r.err.find(c.mustName), std::string::npos) << c.what << ": " << r.err;
        EXPECT_FALSE(fs::exists(out)) << c.what;
        // One error line (warnings about skipped views may come before it).
        EXPECT_EQ(lastLine(r.err).rfind("veinlight calibrate cameras: ", 0), 0u) << r.err;
    }
}

} // namespace
} // namespace vl::test
