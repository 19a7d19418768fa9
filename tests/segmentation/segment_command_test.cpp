// `veinlight segment`, run in-process: outputs on good input; on bad input (unreadable or empty
// image, wrong channel count, FOV of another size, unknown option or config key) exit status
// 2, one line naming the problem, and no output file written.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "daemon/cli/commands.h"
#include "tests/segmentation/synthetic_images.h"
#include "tests/support/test_support.h"

namespace vl::segmentation {
namespace {

namespace fs = std::filesystem;

int runCli(std::vector<std::string> args) {
    const cli::Command* segment = nullptr;
    for (const auto& c : cli::commands())
        if (c.name == "segment")
            segment = &c;
    if (!segment)
        return -1;
    args.insert(args.begin(), "segment");
    std::vector<char*> argv;
    for (auto& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    return segment->run(static_cast<int>(args.size()), argv.data());
}

class SegmentCommand : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = test::scratchDir(std::string("segment_command_") +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        synthetic::Scene s;
        s.size = {320, 256};
        s.handCentre = {160, 128};
        s.handAxes = {300, 230};
        const auto r = synthetic::render(s, {synthetic::straight({160, 128}, 20, 400, 10, 0.25f),
                                             synthetic::straight({160, 128}, 110, 400, 8, 0.2f)});
        gray_ = (dir_ / "hand.png").string();
        cv::imwrite(gray_, r.image);
        cv::Mat colour;
        cv::merge(std::vector<cv::Mat>{r.image, r.image, r.image}, colour);
        colour_ = (dir_ / "hand_colour.png").string();
        cv::imwrite(colour_, colour);
        fov_ = (dir_ / "fov.png").string();
        cv::imwrite(fov_, cv::Mat1b(s.size, uint8_t{255}));
        cv::imwrite((dir_ / "fov_small.png").string(), cv::Mat1b(100, 80, uint8_t{255}));
        std::ofstream((dir_ / "empty.png").string()).flush();
        std::ofstream((dir_ / "bad_key.toml").string()) << "[segmentation]\ncolour = 3\n";
        std::ofstream((dir_ / "small.toml").string())
            << "[segmentation]\ndownsample = 2\nsigma_min_px = 3.0\nsigma_max_px = 6.0\n"
               "hand_mask = false\n";
        inputs_ = listDir();
    }
    std::vector<std::string> listDir() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir_))
            names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }
    std::string out(const std::string& name) const { return (dir_ / name).string(); }
    // Bad input: exit status 2 and the directory unchanged (no output, no temporary).
    void expectBadInput(std::vector<std::string> args) {
        testing::internal::CaptureStderr();
        const int status = runCli(std::move(args));
        const std::string err = testing::internal::GetCapturedStderr();
        EXPECT_EQ(status, 2) << err;
        EXPECT_EQ(listDir(), inputs_) << err;
        EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
        EXPECT_EQ(err.rfind("veinlight segment: ", 0), 0u) << err;
    }

    fs::path dir_;
    std::string gray_, colour_, fov_;
    std::vector<std::string> inputs_;
};

TEST_F(SegmentCommand, WritesMaskSoftMapAndCentrelines) {
    testing::internal::CaptureStdout();
    const int status =
        runCli({gray_, "--out", out("mask.png"), "--prob", out("prob.png"), "--centerlines",
                out("lines.json"), "--fov", fov_, "--config", out("small.toml")});
    testing::internal::GetCapturedStdout();
    ASSERT_EQ(status, 0);
    const cv::Mat mask = cv::imread(out("mask.png"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(mask.type(), CV_8UC1);
    EXPECT_EQ(mask.size(), cv::Size(320, 256));
    double lo, hi;
    cv::minMaxLoc(mask, &lo, &hi);
    EXPECT_EQ(lo, 0);
    EXPECT_EQ(hi, 255);
    EXPECT_EQ(cv::countNonZero((mask != 0) & (mask != 255)), 0);
    const cv::Mat prob = cv::imread(out("prob.png"), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(prob.type(), CV_16UC1);
    std::ifstream in(out("lines.json"));
    const auto j = nlohmann::json::parse(in);
    ASSERT_GE(j["branches"].size(), 2u);
    ASSERT_GE(j["nodes"].size(), 3u);
    const auto& b = j["branches"][0];
    EXPECT_EQ(b["points"].size(), b["widths"].size());
    EXPECT_EQ(b["points"].size(), b["tangents"].size());
    EXPECT_EQ(j["image_size"][0], 320);
}

TEST_F(SegmentCommand, ColourChannelsAndTheGmfBaselineRun) {
    testing::internal::CaptureStdout();
    EXPECT_EQ(runCli({colour_, "--channel", "green", "--out", out("g.png"), "--config",
                      out("small.toml")}),
              0);
    EXPECT_EQ(runCli({colour_, "--out", out("gray.png"), "--method", "gmf"}), 0);
    testing::internal::GetCapturedStdout();
    EXPECT_TRUE(fs::exists(out("g.png")));
    EXPECT_TRUE(fs::exists(out("gray.png")));
}

TEST_F(SegmentCommand, UnreadableImageIsBadInput) {
    expectBadInput({out("missing.png"), "--out", out("mask.png")});
    expectBadInput({out("empty.png"), "--out", out("mask.png")});
    expectBadInput({out("bad_key.toml"), "--out", out("mask.png")}); // not an image
}

TEST_F(SegmentCommand, WrongChannelCountIsBadInput) {
    expectBadInput({gray_, "--channel", "green", "--out", out("mask.png")});
    expectBadInput({gray_, "--channel", "purple", "--out", out("mask.png")});
}

TEST_F(SegmentCommand, FovOfAnotherSizeIsBadInput) {
    expectBadInput({gray_, "--fov", out("fov_small.png"), "--out", out("mask.png")});
    expectBadInput({gray_, "--fov", out("nope.png"), "--out", out("mask.png")});
}

TEST_F(SegmentCommand, UnknownOptionOrConfigKeyIsBadInput) {
    expectBadInput({gray_, "--out", out("mask.png"), "--colour", "red"});
    expectBadInput({gray_, "--out", out("mask.png"), "--config", out("bad_key.toml")});
    expectBadInput({gray_, "--out", out("mask.png"), "--config", out("none.toml")});
    expectBadInput({gray_, "--out", out("mask.png"), "--method", "frangi"});
    expectBadInput({gray_}); // no --out
    expectBadInput({gray_, "--out", out("no_dir/mask.png")});
}

// config/drive.toml names the classifier trained on DRIVE: its mask and probability are
// written (the synthetic image is no retinal photograph; what is checked is that the step
// runs and says so).
TEST_F(SegmentCommand, TheDriveConfigRunsTheClassifierOnTopOfTheIasResult) {
    testing::internal::CaptureStdout();
    const int status = runCli({colour_, "--channel", "green", "--fov", fov_, "--out",
                               out("mask.png"), "--prob", out("prob.png"), "--config",
                               (test::sourceDir() / "config" / "drive.toml").string()});
    const std::string printed = testing::internal::GetCapturedStdout();
    ASSERT_EQ(status, 0) << printed;
    EXPECT_NE(printed.find("ias + classifier"), std::string::npos) << printed;
    const cv::Mat prob = cv::imread(out("prob.png"), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(prob.type(), CV_16UC1);
    EXPECT_EQ(cv::imread(out("mask.png"), cv::IMREAD_UNCHANGED).size(), cv::Size(320, 256));
}

// A model that is not there, not a model, or of other features: exit 2, nothing written.
TEST_F(SegmentCommand, AClassifierModelThatCannotBeUsedIsBadInput) {
    std::ofstream(out("missing_model.toml")) << "[classifier]\nmodel = \"nowhere.yml\"\n";
    std::ofstream(out("not_a_model.toml")) << "[classifier]\nmodel = \"bad_key.toml\"\n";
    std::ofstream(out("old.yml")) << "%YAML:1.0\n---\nformat: \"veinlight vessel classifier 1\"\n"
                                     "threshold: 0.5\nfeatures: [ intensity ]\nlayers:\n"
                                     "  - { weights: !!opencv-matrix { rows: 1, cols: 1, dt: f, "
                                     "data: [ 1.0 ] }, bias: !!opencv-matrix { rows: 1, cols: 1, "
                                     "dt: f, data: [ 0.0 ] } }\n";
    std::ofstream(out("old_model.toml")) << "[classifier]\nmodel = \"old.yml\"\n";
    inputs_ = listDir();
    expectBadInput({gray_, "--out", out("mask.png"), "--config", out("missing_model.toml")});
    expectBadInput({gray_, "--out", out("mask.png"), "--config", out("not_a_model.toml")});
    expectBadInput({gray_, "--out", out("mask.png"), "--config", out("old_model.toml")});
    testing::internal::CaptureStderr();
    runCli({gray_, "--out", out("mask.png"), "--config", out("old_model.toml")});
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("old.yml"), std::string::npos) << err;
    EXPECT_NE(err.find("train it again"), std::string::npos) << err;
}

} // namespace
} // namespace vl::segmentation
