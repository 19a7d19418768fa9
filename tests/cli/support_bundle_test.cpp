// `veinlight support-bundle` from a scratch state and log directory: what the bundle holds,
// the frames limit, a broken config, and the errors for a bad --out.
#include <chrono>
#include <fstream>

#include <gtest/gtest.h>

#include "daemon/cli/support_bundle.h"
#include "tests/cli/tar_reader.h"
#include "tests/support/test_support.h"

namespace vl::cli {
int runSupportBundle(int argc, char** argv);

namespace {

namespace fs = std::filesystem;

void writeText(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
}

// Files named in order of age: the last one written is the newest.
void writeFrames(const fs::path& dir, const std::string& stem, int count) {
    const auto base = fs::file_time_type::clock::now() - std::chrono::hours(1);
    for (int i = 0; i < count; ++i) {
        const fs::path p = dir / (stem + std::to_string(100 + i) + ".png");
        writeText(p, "png " + std::to_string(i));
        fs::last_write_time(p, base + std::chrono::seconds(i));
    }
}

struct Rig {
    fs::path root, state, logs, display, config;
};

Rig makeRig(const std::string& name, const std::string& extraConfig = "") {
    Rig r;
    r.root = test::scratchDir(name);
    r.state = r.root / "state";
    r.logs = r.root / "log";
    r.display = r.root / "display";
    writeText(r.state / "status.json", "{\"mode\": \"nir\", \"processed_fps\": 29.5}\n");
    writeText(r.state / "calib.yaml", "%YAML:1.0\nleft: {}\n");
    writeFrames(r.state / "capture" / "frames", "left_", 15);
    writeText(r.state / "capture" / "index.json", "{}\n");
    writeText(r.logs / "veinlightd.log", "[info] ready: frames flowing\n");
    writeText(r.logs / "veinlightd.1.log", "[info] metrics: mode=nir\n");
    writeFrames(r.display, "frame_", 3);
    r.config = r.root / "veinlight.toml";
    writeText(r.config, "[display]\nbackend = \"png\"\ndir = \"" + r.display.string() +
                            "\"\n[pipeline]\ncalibration = \"" + (r.state / "calib.yaml").string() +
                            "\"\n[log]\ndir = \"" + r.logs.string() +
                            "\"\n[metrics]\nstate_dir = \"" + r.state.string() + "\"\n" +
                            extraConfig);
    return r;
}

int run(std::vector<std::string> args) {
    args.insert(args.begin(), "support-bundle");
    std::vector<char*> argv;
    for (std::string& a : args)
        argv.push_back(a.data());
    return runSupportBundle(static_cast<int>(argv.size()), argv.data());
}

// The archive's files below its single top folder.
std::map<std::string, std::string> bundleFiles(const fs::path& path) {
    std::map<std::string, std::string> out;
    for (auto& [name, bytes] : test::readTarGz(path)) {
        EXPECT_EQ(name.rfind("veinlight-support-", 0), 0U) << name;
        out[name.substr(name.find('/') + 1)] = bytes;
    }
    return out;
}

TEST(SupportBundle, HoldsLogsStatusConfigCalibrationVersionsAndNewestFrames) {
    const Rig r = makeRig("support_bundle_contents");
    const fs::path out = r.root / "bundle.tar.gz";
    ASSERT_EQ(
        run({"--out", out.string(), "--config", r.config.string(), "--frames", "4", "--no-system"}),
        0);
    const auto files = bundleFiles(out);
    ASSERT_FALSE(files.empty()) << out << " is not a readable .tar.gz";

    EXPECT_EQ(files.at("state/status.json"), "{\"mode\": \"nir\", \"processed_fps\": 29.5}\n");
    EXPECT_EQ(files.at("calibration/calib.yaml"), "%YAML:1.0\nleft: {}\n");
    EXPECT_EQ(files.at("logs/veinlightd.log"), "[info] ready: frames flowing\n");
    EXPECT_EQ(files.at("logs/veinlightd.1.log"), "[info] metrics: mode=nir\n");
    EXPECT_EQ(files.count("config/veinlight.toml"), 1U);
    EXPECT_NE(files.at("config/check.txt").find(": ok"), std::string::npos);
    EXPECT_NE(files.at("config/effective.toml").find("[metrics]"), std::string::npos);
    EXPECT_NE(files.at("versions.txt").find(std::string("veinlight ") + VEINLIGHT_VERSION),
              std::string::npos);
    EXPECT_NE(files.at("versions.txt").find("kernel "), std::string::npos);
    EXPECT_NE(files.at("versions.txt").find("OpenCV "), std::string::npos);
    EXPECT_NE(files.at("opencv-build-info.txt").find("General configuration"), std::string::npos);
    EXPECT_EQ(files.count("state/capture/index.json"), 1U);

    // Of 15 frames, the newest 4 (written last: left_111 .. left_114).
    int frames = 0;
    for (const auto& [name, bytes] : files)
        if (name.rfind("state/capture/frames/", 0) == 0)
            ++frames;
    EXPECT_EQ(frames, 4);
    EXPECT_EQ(files.count("state/capture/frames/left_114.png"), 1U);
    EXPECT_EQ(files.count("state/capture/frames/left_111.png"), 1U);
    EXPECT_EQ(files.count("state/capture/frames/left_110.png"), 0U);
    // The png display's folder lies outside the state directory: collected on its own.
    EXPECT_EQ(files.count("frames/display/frame_102.png"), 1U);

    const std::string& manifest = files.at("MANIFEST.txt");
    EXPECT_NE(manifest.find("state/status.json"), std::string::npos);
    EXPECT_NE(manifest.find("15 images, the newest 4 included"), std::string::npos) << manifest;
    EXPECT_EQ(files.count("system/journal.txt"), 0U) << "--no-system";

    // Atomic: nothing but the bundle was left in its folder.
    for (const auto& e : fs::directory_iterator(r.root))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(SupportBundle, OptionsOverrideTheConfigsFolders) {
    const Rig r = makeRig("support_bundle_overrides");
    const fs::path otherLogs = r.root / "other-log";
    writeText(otherLogs / "veinlightd.log", "other\n");
    const fs::path out = r.root / "b.tar.gz";
    ASSERT_EQ(run({"--out", out.string(), "--config", r.config.string(), "--log-dir",
                   otherLogs.string(), "--no-system"}),
              0);
    const auto files = bundleFiles(out);
    EXPECT_EQ(files.at("logs/veinlightd.log"), "other\n");
    EXPECT_EQ(files.count("logs/veinlightd.1.log"), 0U);
}

TEST(SupportBundle, ABrokenConfigStillGivesABundle) {
    const Rig r = makeRig("support_bundle_broken_config", "[bogus]\nx = 1\n");
    const fs::path out = r.root / "b.tar.gz";
    SupportBundleOptions o;
    o.out = out;
    o.config = r.config;
    o.stateDir = r.state;
    o.logDir = r.logs;
    o.system = false;
    auto report = writeSupportBundle(o);
    ASSERT_TRUE(report) << report.error().message;
    const auto files = bundleFiles(out);
    EXPECT_NE(files.at("config/check.txt").find("bogus"), std::string::npos);
    EXPECT_EQ(files.count("state/status.json"), 1U) << "--state-dir still applies";
    EXPECT_EQ(files.count("logs/veinlightd.log"), 1U);
}

TEST(SupportBundle, MissingSourcesAreNotesNotErrors) {
    const fs::path root = test::scratchDir("support_bundle_empty");
    SupportBundleOptions o;
    o.out = root / "b.tar.gz";
    o.config = root / "absent.toml";
    o.stateDir = root / "no-state";
    o.logDir = root / "no-log";
    o.system = false;
    auto report = writeSupportBundle(o);
    ASSERT_TRUE(report) << report.error().message;
    std::string notes;
    for (const auto& n : report->notes)
        notes += n + "\n";
    EXPECT_NE(notes.find("absent.toml: no such file"), std::string::npos) << notes;
    EXPECT_NE(notes.find("no-state: no such directory"), std::string::npos) << notes;
    EXPECT_EQ(bundleFiles(o.out).count("versions.txt"), 1U);
}

TEST(SupportBundle, BadOutIsAClearError) {
    const fs::path root = test::scratchDir("support_bundle_bad_out");
    EXPECT_EQ(run({"--no-system"}), 2) << "--out is required";
    SupportBundleOptions o;
    o.out = root / "missing-folder" / "b.tar.gz";
    o.system = false;
    auto report = writeSupportBundle(o);
    ASSERT_FALSE(report);
    EXPECT_EQ(report.error().exitStatus(), 1);
    EXPECT_NE(report.error().message.find((root / "missing-folder").string()), std::string::npos)
        << report.error().message;
    EXPECT_EQ(run({"--out", (root / "missing-folder" / "b.tar.gz").string(), "--no-system"}), 1);
    EXPECT_EQ(run({"--out", (root / "b.tar.gz").string(), "--frames", "x"}), 2);
}

} // namespace
} // namespace vl::cli
