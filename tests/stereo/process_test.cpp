// `veinlight process` on small simulated hand captures: every output of the spec for the first
// NIR frame (veins.json with radius and depth, both masks, skin.ply, projector.png,
// veins_mesh.ply), --frame / --all, and its refusals of bad input (one line naming the file and
// the problem, exit status 2, nothing written). Accuracy is stereo_test's and stereo_eval's
// business: these captures are quarter-size.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "daemon/cli/commands.h"
#include "hal/io/calib_file.h"
#include "hal/io/ply_file.h"
#include "hal/io/veins_json.h"
#include "hal/sim/capture_renderer.h"
#include "tests/support/test_support.h"

namespace vl::cli {
int runProcess(int argc, char** argv);
} // namespace vl::cli

namespace vl {
namespace {

namespace fs = std::filesystem;

struct CliRun {
    int status = 0;
    std::string out, err;
};

CliRun process(const std::vector<std::string>& args) {
    std::vector<std::string> all(1, std::string("process"));
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all)
        argv.push_back(a.data());
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    CliRun r;
    r.status = cli::runProcess(static_cast<int>(argv.size()), argv.data());
    r.out = testing::internal::GetCapturedStdout();
    r.err = testing::internal::GetCapturedStderr();
    return r;
}

std::string readText(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream buffer;
    buffer << in.rdbuf();
    return buffer.str();
}

int lines(const std::string& s) {
    return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

class ProcessVeins : public testing::Test {
protected:
    // Two quarter-size hand captures for the suite: one NIR pair with the Gray set, and a
    // two-frame moving sequence without it.
    static void SetUpTestSuite() {
        // One source per process: ctest runs each test in its own process, in parallel.
        const fs::path root =
            test::scratchDir("stereo_process_source_" + std::to_string(::getpid()));
        sim::CaptureSpec spec;
        spec.seed = 2;
        spec.cameraSize = {640, 512};
        spec.projectorSize = {640, 360};
        single_ = root / "single";
        auto s = sim::renderCapture(spec, single_);
        ASSERT_TRUE(s.ok()) << s.error().message;
        spec.frames = 2;
        spec.motion = "moving";
        spec.writeGray = false;
        sequence_ = root / "sequence";
        s = sim::renderCapture(spec, sequence_);
        ASSERT_TRUE(s.ok()) << s.error().message;
    }

    static void TearDownTestSuite() {
        std::error_code ec;
        fs::remove_all(single_.parent_path(), ec);
    }

    void SetUp() override {
        const std::string name = testing::UnitTest::GetInstance()->current_test_info()->name();
        dir_ = test::scratchDir("stereo_process_" + name);
        capture_ = dir_ / "capture";
        out_ = dir_ / "out";
        fs::copy(single_, capture_, fs::copy_options::recursive);
    }

    [[nodiscard]] bool nothingWritten() const { return !fs::exists(out_); }

    static fs::path single_, sequence_;
    fs::path dir_, capture_, out_;
};

fs::path ProcessVeins::single_, ProcessVeins::sequence_;

TEST_F(ProcessVeins, WritesEveryOutputOfTheSpec) {
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    for (const char* name : {"veins.json", "left_mask.png", "right_mask.png", "skin.ply",
                             "projector.png", "veins_mesh.ply"})
        EXPECT_TRUE(fs::exists(out_ / name)) << name;
    auto veins = io::readVeinsJson(out_ / "veins.json");
    ASSERT_TRUE(veins.ok()) << veins.error().message;
    EXPECT_TRUE(veins->veins.hasDepth) << "gray/ is present: depth_mm expected";
    EXPECT_FALSE(veins->veins.veins.empty());
    // Plausible values, not accuracy (the captures are quarter-size): every radius positive,
    // the medians of radius and depth those of a hand's superficial veins.
    std::vector<float> radius, depth;
    for (const auto& s : veins->veins.samples) {
        EXPECT_GT(s.radiusMm, 0.f);
        EXPECT_GT(s.position[2], 200.f);
        EXPECT_LT(s.position[2], 500.f);
        radius.push_back(s.radiusMm);
        if (s.depthMm == s.depthMm) // not NaN
            depth.push_back(s.depthMm);
    }
    ASSERT_FALSE(radius.empty());
    ASSERT_FALSE(depth.empty());
    std::nth_element(radius.begin(), radius.begin() + radius.size() / 2, radius.end());
    std::nth_element(depth.begin(), depth.begin() + depth.size() / 2, depth.end());
    EXPECT_GT(radius[radius.size() / 2], 0.3f);
    // At quarter size a vein is 1-2 working pixels wide (the segmentation works at 1/4), and
    // the widths come out up to about 1.6x the simulator's 0.75-2 mm radii (median 2.9-3.2 mm
    // here); at full size the median radius error is 0.04-0.28 mm (docs/stereo.md).
    EXPECT_LT(radius[radius.size() / 2], 3.5f);
    EXPECT_GT(depth[depth.size() / 2], 0.f);
    EXPECT_LT(depth[depth.size() / 2], 10.f);
    EXPECT_GT(veins->timing.segmentationMs, 0.0);
    // The raw file has the spec's keys.
    const std::string text = readText(out_ / "veins.json");
    for (const char* key : {"\"units\": \"mm\"", "\"frame\": \"left_camera\"", "\"radius_mm\"",
                            "\"depth_mm\"", "\"timing_ms\"", "\"matching\"", "\"reconstruction\""})
        EXPECT_NE(text.find(key), std::string::npos) << key;
    // Beside them, apart: what no stereo match measured, with points and radii but no depth.
    const auto j = nlohmann::json::parse(text);
    ASSERT_TRUE(j.contains("unmeasured_veins"));
    ASSERT_TRUE(j["unmeasured_veins"].is_array());
    for (const auto& v : j["unmeasured_veins"]) {
        EXPECT_FALSE(v.contains("depth_mm"));
        EXPECT_EQ(v["points"].size(), v["radius_mm"].size());
    }
    for (const char* name : {"left_mask.png", "right_mask.png"}) {
        const cv::Mat mask = cv::imread((out_ / name).string(), cv::IMREAD_UNCHANGED);
        EXPECT_EQ(mask.size(), cv::Size(640, 512)) << name;
        ASSERT_EQ(mask.type(), CV_8UC1) << name;
        const int on = cv::countNonZero(mask == 255), off = cv::countNonZero(mask == 0);
        EXPECT_EQ(on + off, mask.rows * mask.cols) << name << ": only 0 and 255";
        EXPECT_GT(on, 0) << name;
    }
    auto skin = io::readPly(out_ / "skin.ply");
    ASSERT_TRUE(skin.ok()) << skin.error().message;
    EXPECT_GT(skin->size(), 1000u);
    const cv::Mat proj = cv::imread((out_ / "projector.png").string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(proj.size(), cv::Size(640, 360));
    EXPECT_EQ(proj.channels(), 3);
    EXPECT_GT(cv::countNonZero(proj.reshape(1)), 0);
    std::ifstream mesh(out_ / "veins_mesh.ply");
    std::string magic, format;
    std::getline(mesh, magic);
    std::getline(mesh, format);
    EXPECT_EQ(magic, "ply");
    EXPECT_EQ(format, "format binary_little_endian 1.0");
    EXPECT_EQ(lines(r.out), 2) << r.out; // one summary line per output group
}

// The [stereo] section of --config reaches the reconstruction: veins shorter than 1 m are
// dropped, so there are none, which the run says.
TEST_F(ProcessVeins, StereoSectionOfTheConfigApplies) {
    fs::create_directories(dir_);
    const fs::path config = dir_ / "stereo.toml";
    std::ofstream(config) << "[stereo]\nmin_vein_mm = 1000\n";
    const CliRun r =
        process({capture_.string(), "--out", out_.string(), "--config", config.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("no veins found"), std::string::npos) << r.err;
    auto veins = io::readVeinsJson(out_ / "veins.json");
    ASSERT_TRUE(veins.ok()) << veins.error().message;
    EXPECT_TRUE(veins->veins.veins.empty());
}

// Once the capture's skin is scanned its shading is divided out of the NIR frames before they
// are segmented (segmentation.skin_shading; the accuracy it brings: segmentation_sim_test).
TEST_F(ProcessVeins, SegmentsWithTheSkinScansShadingUnlessTheConfigSaysNot) {
    CliRun r = process({capture_.string(), "--out", out_.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("(the skin scan's shading divided out)"), std::string::npos) << r.out;
    const cv::Mat shaded = cv::imread((out_ / "left_mask.png").string(), cv::IMREAD_GRAYSCALE);
    fs::create_directories(dir_);
    const fs::path config = dir_ / "no_shading.toml";
    std::ofstream(config) << "[segmentation]\nskin_shading = false\n";
    const fs::path plainOut = dir_ / "plain";
    r = process({capture_.string(), "--out", plainOut.string(), "--config", config.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.out.find("shading"), std::string::npos) << r.out;
    const cv::Mat plain = cv::imread((plainOut / "left_mask.png").string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(shaded.empty() || plain.empty());
    EXPECT_GT(cv::countNonZero(shaded != plain), 100);
}

TEST_F(ProcessVeins, WithoutProjectorNodesWarnsAndSkipsProjectorPng) {
    auto calib = io::readCalibFile(capture_ / "calib.yaml");
    ASSERT_TRUE(calib.ok());
    calib->projector.reset();
    calib->leftToProjector.reset();
    ASSERT_TRUE(io::writeCalibFile(capture_ / "calib.yaml", *calib).ok());
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("projector.png not written"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_TRUE(fs::exists(out_ / "veins.json"));
    EXPECT_TRUE(fs::exists(out_ / "left_mask.png"));
    EXPECT_TRUE(fs::exists(out_ / "right_mask.png"));
    EXPECT_FALSE(fs::exists(out_ / "projector.png"));
    // The skin still comes from the two cameras' Gray codes, and with it the depth.
    EXPECT_TRUE(fs::exists(out_ / "skin.ply"));
    auto veins = io::readVeinsJson(out_ / "veins.json");
    ASSERT_TRUE(veins.ok());
    EXPECT_TRUE(veins->veins.hasDepth);
}

// A knocked device's capture: its own scan contradicts calib.yaml, and the run says so.
TEST_F(ProcessVeins, ACalibrationTheScanContradictsIsNamedInAWarning) {
    auto calib = io::readCalibFile(capture_ / "calib.yaml");
    ASSERT_TRUE(calib.ok() && calib->leftToRight);
    cv::Matx33d turn; // the right camera turned 0.2 degree about its centre: ~4 px here
    cv::Rodrigues(cv::Vec3d(0.2 * CV_PI / 180.0, 0, 0), turn);
    calib->leftToRight =
        geometry::RigidTransform{turn * calib->leftToRight->R, turn * calib->leftToRight->t};
    ASSERT_TRUE(io::writeCalibFile(capture_ / "calib.yaml", *calib).ok());
    CliRun r = process({capture_.string(), "--out", out_.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("calib.yaml does not hold on this capture's scan (epipolar left-right: "
                         "median"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    // pipeline.check_calibration = false: no check, no warning.
    const fs::path config = dir_ / "no_check.toml";
    std::ofstream(config) << "[pipeline]\ncheck_calibration = false\n";
    fs::remove_all(out_);
    r = process({capture_.string(), "--out", out_.string(), "--config", config.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find("does not hold"), std::string::npos) << r.err;
}

TEST_F(ProcessVeins, ImageWhoseSizeDisagreesWithCalib) {
    const fs::path bad = capture_ / "nir" / "right_0000.png";
    ASSERT_TRUE(cv::imwrite(bad.string(), cv::Mat(256, 320, CV_8UC1, cv::Scalar(90))));
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("right_0000.png"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("320x256"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_TRUE(nothingWritten());
}

TEST_F(ProcessVeins, BadGrayImageWritesNoVeinsEither) {
    // Found after the NIR pair was loaded: still one line, and no OUT at all.
    const fs::path bad = capture_ / "gray" / "right_row_00_neg.png";
    ASSERT_TRUE(cv::imwrite(bad.string(), cv::Mat(100, 120, CV_8UC1, cv::Scalar(7))));
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("right_row_00_neg.png"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_TRUE(nothingWritten());
}

TEST_F(ProcessVeins, OneViewMissing) {
    fs::remove(capture_ / "nir" / "left_0000.png");
    const CliRun r = process({capture_.string(), "--out", out_.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("left_0000.png"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_TRUE(nothingWritten());
}

// What a copy that broke off, a wrong file under the right name or an emptied file does to each
// file of a capture: the same refusal every time (hal/io's damaged-file suite does the readers'
// side at many more points).
TEST_F(ProcessVeins, EveryFileOfTheCaptureDamagedIsBadInputNamingIt) {
    const std::vector<std::string> files = {"calib.yaml",          "gray/patterns.yaml",
                                            "nir/left_0000.png",   "nir/right_0000.png",
                                            "gray/left_white.png", "gray/right_col_03_pos.png"};
    const auto pristine = [&](const std::string& file) { return readText(single_ / file); };
    for (const std::string& file : files) {
        const std::string whole = pristine(file);
        ASSERT_FALSE(whole.empty()) << file;
        for (const auto& [what, bytes] : test::damagedCopies(whole)) {
            {
                std::ofstream out(capture_ / file, std::ios::binary | std::ios::trunc);
                out << bytes;
            }
            const CliRun r = process({capture_.string(), "--out", out_.string()});
            EXPECT_EQ(r.status, 2) << file << " " << what << ": " << r.err;
            EXPECT_NE(r.err.find(fs::path(file).filename().string()), std::string::npos)
                << file << " " << what << ": " << r.err;
            EXPECT_EQ(lines(r.err), 1) << file << " " << what << ": " << r.err;
            EXPECT_TRUE(nothingWritten()) << file << " " << what;
        }
        std::ofstream(capture_ / file, std::ios::binary | std::ios::trunc) << whole;
    }
}

TEST_F(ProcessVeins, FramesOfASequence) {
    const fs::path seq = dir_ / "sequence";
    fs::copy(sequence_, seq, fs::copy_options::recursive);
    CliRun r = process({seq.string(), "--out", out_.string(), "--frame", "1"});
    ASSERT_EQ(r.status, 0) << r.err;
    auto veins = io::readVeinsJson(out_ / "veins.json");
    ASSERT_TRUE(veins.ok());
    const std::string text = readText(out_ / "veins.json");
    EXPECT_NE(text.find("\"frame_index\": 1"), std::string::npos);
    EXPECT_FALSE(veins->veins.hasDepth) << "no gray/: no depth";

    const fs::path all = dir_ / "all";
    r = process({seq.string(), "--out", all.string(), "--all"});
    ASSERT_EQ(r.status, 0) << r.err;
    for (const char* f : {"0000", "0001"})
        for (const char* name :
             {"veins.json", "left_mask.png", "right_mask.png", "projector.png", "veins_mesh.ply"})
            EXPECT_TRUE(fs::exists(all / "frames" / f / name)) << f << "/" << name;
    EXPECT_TRUE(fs::exists(all / "veins.json"));
    EXPECT_EQ(lines(r.out), 2) << r.out; // one line per frame, the first naming both places
    EXPECT_EQ(readText(all / "veins.json"), readText(all / "frames" / "0000" / "veins.json"));

    r = process({seq.string(), "--out", (dir_ / "x").string(), "--frame", "7"});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("left_0007.png"), std::string::npos) << r.err;
    r = process({seq.string(), "--out", (dir_ / "x").string(), "--frame", "1", "--all"});
    EXPECT_EQ(r.status, 2);
    EXPECT_FALSE(fs::exists(dir_ / "x"));
}

} // namespace
} // namespace vl
