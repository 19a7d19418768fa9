// `veinlight process` on simulated captures: the skin.ply it writes, and its refusals of bad
// input (one line naming the file and the problem, exit status 2, nothing written).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "daemon/cli/commands.h"
#include "hal/io/ply_file.h"
#include "hal/sim/capture_renderer.h"
#include "hal/sim/ground_truth.h"
#include "tests/support/test_support.h"

namespace vl::cli {
int runProcess(int argc, char** argv);
} // namespace vl::cli

namespace vl {
namespace {

namespace fs = std::filesystem;

struct CliRun {
    int status = 0;
    std::string err;
};

CliRun process(std::vector<std::string> args) {
    args.insert(args.begin(), "process");
    std::vector<char*> argv;
    for (auto& a : args)
        argv.push_back(a.data());
    testing::internal::CaptureStderr();
    CliRun r;
    r.status = cli::runProcess(static_cast<int>(argv.size()), argv.data());
    r.err = testing::internal::GetCapturedStderr();
    return r;
}

class ProcessCommand : public testing::Test {
protected:
    // One small simulated plane capture for the whole suite (rendering dominates the time).
    static void SetUpTestSuite() {
        // Per process: CTest runs each test of the suite as its own process, in parallel.
        source_ =
            test::scratchDir("process_command_source_" + std::to_string(::getpid())) / "capture";
        sim::CaptureSpec spec;
        spec.kind = sim::CaptureKind::Plane;
        spec.seed = 3;
        spec.tiltDeg = 15;
        spec.writeNir = false;
        spec.cameraSize = {320, 256};
        spec.projectorSize = {320, 180};
        const auto s = sim::renderCapture(spec, source_);
        ASSERT_TRUE(s.ok()) << s.error().message;
    }
    static void TearDownTestSuite() {
        std::error_code ec;
        fs::remove_all(source_.parent_path(), ec);
    }

    void SetUp() override {
        const std::string name = testing::UnitTest::GetInstance()->current_test_info()->name();
        dir_ = test::scratchDir("process_command_" + name);
        capture_ = dir_ / "capture";
        out_ = dir_ / "out";
        fs::copy(source_, capture_, fs::copy_options::recursive);
    }

    [[nodiscard]] bool nothingWritten() const { return !fs::exists(out_); }

    static fs::path source_;
    fs::path dir_, capture_, out_;
};

fs::path ProcessCommand::source_;

TEST_F(ProcessCommand, WritesTheSkinCloudOfAPlane) {
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    auto points = io::readPly(out_ / "skin.ply");
    ASSERT_TRUE(points.ok()) << points.error().message;
    ASSERT_GT(points->size(), 30000u);
    auto gt = sim::GroundTruth::load(capture_);
    ASSERT_TRUE(gt.ok()) << gt.error().message;
    std::vector<double> errors;
    for (size_t i = 0; i < points->size(); i += 17) {
        const cv::Point3f& p = (*points)[i];
        const auto near = gt->closestSkinPoint({p.x, p.y, p.z});
        ASSERT_TRUE(near.has_value());
        errors.push_back(std::abs(near->distance));
    }
    std::nth_element(errors.begin(), errors.begin() + static_cast<long>(errors.size() / 2),
                     errors.end());
    // Quarter-size cameras (1.3 mm pixels at the plane): still a fraction of a millimetre.
    EXPECT_LT(errors[errors.size() / 2], 0.3);
    // ASCII on request, the same points.
    const fs::path asciiOut = dir_ / "ascii";
    ASSERT_EQ(process({capture_.string(), "--out", asciiOut.string(), "--ascii"}).status, 0);
    std::ifstream in(asciiOut / "skin.ply");
    std::string first, second;
    std::getline(in, first);
    std::getline(in, second);
    EXPECT_EQ(second, "format ascii 1.0");
    auto again = io::readPly(asciiOut / "skin.ply");
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again->size(), points->size());
}

TEST_F(ProcessCommand, MissingPatternImage) {
    fs::remove(capture_ / "gray" / "left_col_03_pos.png");
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("left_col_03_pos.png"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_TRUE(nothingWritten());
}

TEST_F(ProcessCommand, ImageOfTheWrongSize) {
    const fs::path bad = capture_ / "gray" / "right_row_02_neg.png";
    ASSERT_TRUE(cv::imwrite(bad.string(), cv::Mat(80, 100, CV_8UC1, cv::Scalar(7))));
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("right_row_02_neg.png"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("size 100x80"), std::string::npos) << r.err;
    EXPECT_TRUE(nothingWritten());
}

TEST_F(ProcessCommand, PatternsYamlThatDisagreesWithTheFiles) {
    // A stripe width of 4: one bit fewer per axis than the images on disk.
    const fs::path yaml = capture_ / "gray" / "patterns.yaml";
    std::ifstream in(yaml);
    std::stringstream buffer;
    buffer << in.rdbuf();
    std::string text = buffer.str();
    in.close();
    const auto replace = [&](const std::string& key, int value) {
        const size_t at = text.find(key + ":");
        ASSERT_NE(at, std::string::npos) << key;
        const size_t end = text.find('\n', at);
        text.replace(at, end - at, key + ": " + std::to_string(value));
    };
    replace("pixels_per_code", 4);
    replace("col_bits", 7);
    replace("row_bits", 6);
    replace("col_shift", 24);
    replace("row_shift", 9);
    std::ofstream(yaml) << text;
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("gray/"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("not in the pattern set of patterns.yaml"), std::string::npos) << r.err;
    EXPECT_TRUE(nothingWritten());

    // And a count that contradicts the formulas.
    replace("pixels_per_code", 2);
    replace("col_bits", 9); // 320 / 2 = 160 codes: 8 bits
    std::ofstream(yaml) << text;
    const CliRun r2 = process({capture_.string(), "--out", out_.string()});
    EXPECT_EQ(r2.status, 2);
    EXPECT_NE(r2.err.find("patterns.yaml: col_bits = 9"), std::string::npos) << r2.err;
}

TEST_F(ProcessCommand, NoLitPixels) {
    // The projector never reached the scene: white looks like black in both views.
    for (const char* view : {"left", "right"})
        fs::copy_file(capture_ / "gray" / (std::string(view) + "_black.png"),
                      capture_ / "gray" / (std::string(view) + "_white.png"),
                      fs::copy_options::overwrite_existing);
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("gray/left_*.png"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no lit pixels"), std::string::npos) << r.err;
    EXPECT_TRUE(nothingWritten());
}

TEST_F(ProcessCommand, ImagesThatShowOtherPatterns) {
    // Every column pattern replaced by the white image: the codes are garbage.
    for (int k = 0; k < 8; ++k)
        for (const char* sign : {"pos", "neg"}) {
            char name[64];
            std::snprintf(name, sizeof name, "left_col_%02d_%s.png", k, sign);
            fs::copy_file(capture_ / "gray" / (k % 2 ? "left_black.png" : "left_white.png"),
                          capture_ / "gray" / name, fs::copy_options::overwrite_existing);
        }
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("do not show this layout's patterns"), std::string::npos) << r.err;
    EXPECT_TRUE(nothingWritten());
}

TEST_F(ProcessCommand, AFailedRunLeavesOldOutputsAlone) {
    fs::create_directories(out_);
    std::ofstream(out_ / "skin.ply") << "old";
    fs::remove(capture_ / "gray" / "right_black.png");
    EXPECT_EQ(process({capture_.string(), "--out", out_.string()}).status, 2);
    std::ifstream in(out_ / "skin.ply");
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "old");
    EXPECT_EQ(std::distance(fs::directory_iterator(out_), fs::directory_iterator()), 1);
}

TEST_F(ProcessCommand, BadArguments) {
    CliRun r = process({capture_.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    r = process({(dir_ / "nowhere").string(), "--out", out_.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("nowhere: not a directory"), std::string::npos) << r.err;
    r = process(
        {capture_.string(), "--out", out_.string(), "--config", (dir_ / "x.toml").string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(nothingWritten());
    fs::remove_all(capture_ / "gray");
    r = process({capture_.string(), "--out", out_.string()});
    EXPECT_EQ(r.status, 2) << r.err; // a capture with neither nir/ nor gray/ is refused
    EXPECT_TRUE(nothingWritten());
}

} // namespace
} // namespace vl
