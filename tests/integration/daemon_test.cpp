// veinlightd on the simulated rig: READY, projector frames with an overlay, a skin scan in an
// idle window, LEDs following the modes, metrics in the log, a good and a bad reload, SIGTERM
// handled within 2 s with exit status 0; a calib.yaml of another shape leaves it running.
#include <filesystem>
#include <fstream>
#include <regex>
#include <signal.h>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hal/io/calib_file.h"
#include "hal/io/capture_dir.h"
#include "tests/support/notify_socket.h"
#include "tests/support/process.h"
#include "tests/support/test_support.h"

namespace vl::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// The daemon's log and notify socket, read every 50 ms.
bool waitFor(const std::function<bool()>& cond, std::chrono::milliseconds timeout) {
    return eventually(cond, timeout, 50ms);
}

int countMatches(const std::string& text, const std::string& re) {
    const std::regex r(re);
    return static_cast<int>(
        std::distance(std::sregex_iterator(text.begin(), text.end(), r), std::sregex_iterator()));
}

TEST(Daemon, RunsOnTheSimulatedRigReloadsAndStopsCleanly) {
    const fs::path dir = scratchDir("daemon_demo");
    const fs::path config = dir / "veinlight.toml";
    fs::copy_file(sourceDir() / "config" / "demo.toml", config);
    NotifySocket notify(dir / "notify.sock");

    const std::vector<std::string> argv = {
        (binaryDir() / "daemon" / "veinlightd").string(), "--config", config.string(), "--set",
        "display.dir=" + (dir / "frames").string(), "--set", "log.dir=" + (dir / "log").string(),
        "--set", "metrics.state_dir=" + (dir / "state").string(), "--set", "metrics.interval_s=1",
        "--set", "schedule.still_ms=800",
        // This test checks behaviour, not speed (the benchmarks and the metrics measure that):
        // generous limits keep it meaningful on a slow or busy machine.
        "--set", "schedule.scan_timeout_ms=30000", "--set", "display.max_overlay_age_ms=1500",
        // One scan while the test looks: the hand stays still, no periodic rescan. Under load
        // the low-priority recording of a scan can take longer than rescan_s, and a newer scan
        // would replace it before it is written.
        "--set", "sim.still_s=600", "--set", "schedule.rescan_s=600"};
    ChildProcess d(argv, dir,
                   {{"NOTIFY_SOCKET", notify.path().string()}, {"WATCHDOG_USEC", "2000000"}});

    ASSERT_TRUE(waitFor([&] { return notify.received("READY=1"); }, 30s)) << "no READY=1; stderr:\n"
                                                                          << d.stderrText();
    ASSERT_TRUE(waitFor([&] { return notify.received("WATCHDOG=1"); }, 3s));

    const fs::path log = dir / "log" / "veinlightd.log";
    // Not necessarily the first scan: on a busy machine a pattern frame can be dropped, and that
    // scan is then retried (the log says why).
    const auto logHas = [&](const char* pattern) {
        return std::regex_search(readFile(log), std::regex(pattern));
    };
    ASSERT_TRUE(waitFor([&] { return logHas("scan [0-9]+: skin model"); }, 60s))
        << "no skin scan in the idle window; log:\n"
        << readFile(log);

    // The scan is kept as a capture directory (written at low priority after decoding).
    ASSERT_TRUE(waitFor([&] { return logHas("scan [0-9]+: recorded"); }, 60s));

    // Until that scan the 2D overlay was shown, and said why; with the skin, the 3D veins.
    EXPECT_TRUE(logHas("the 2D overlay is shown: no skin scan yet")) << readFile(log);
    ASSERT_TRUE(waitFor([&] { return logHas("the 3D veins are shown"); }, 30s))
        << "no 3D overlay after the scan; log:\n"
        << readFile(log);

    // A good reload (a hot key) and a bad one (an unknown section).
    {
        std::string text = readFile(sourceDir() / "config" / "demo.toml");
        text =
            std::regex_replace(text, std::regex("\\[pipeline\\]"), "[pipeline]\nbudget_ms = 30.0");
        std::ofstream(config, std::ios::trunc) << text;
    }
    d.signal(SIGHUP);
    ASSERT_TRUE(
        waitFor([&] { return readFile(log).find("reload: applied") != std::string::npos; }, 5s))
        << readFile(log);
    EXPECT_TRUE(notify.received("RELOADING=1"));
    { std::ofstream(config, std::ios::app) << "\n[bogus]\nkey = 1\n"; }
    d.signal(SIGHUP);
    ASSERT_TRUE(
        waitFor([&] { return readFile(log).find("reload rejected") != std::string::npos; }, 5s));
    EXPECT_NE(readFile(log).find("bogus"), std::string::npos) << "the error names the section";
    std::this_thread::sleep_for(1500ms);
    ASSERT_TRUE(d.running()) << "a bad reload must not stop the service";

    const auto t0 = std::chrono::steady_clock::now();
    d.signal(SIGTERM);
    const auto status = d.wait(5s);
    const double stopS =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(status.has_value());
    EXPECT_EQ(*status, 0);
    EXPECT_LT(stopS, 2.0);
    EXPECT_TRUE(notify.received("STOPPING=1"));

    // Projector frames were written and show an overlay.
    int frames = 0;
    int withOverlay = 0;
    for (const auto& e : fs::directory_iterator(dir / "frames")) {
        if (e.path().filename().string().rfind("frame_", 0) != 0)
            continue;
        ++frames;
        const cv::Mat img = cv::imread(e.path().string());
        ASSERT_FALSE(img.empty());
        std::vector<cv::Mat> ch;
        cv::split(img, ch);
        if (cv::countNonZero(ch[1] > 128) > 200)
            ++withOverlay;
    }
    EXPECT_GT(frames, 3);
    EXPECT_GT(withOverlay, 0) << "no projector frame shows veins";
    EXPECT_TRUE(fs::exists(dir / "frames" / "last.png"));

    const std::string text = readFile(log);
    EXPECT_GE(countMatches(text, "metrics: mode="), 3);
    // LEDs follow the modes: off when a scan starts, on again when it ends.
    const size_t scanStart = text.find("-> SCAN");
    ASSERT_NE(scanStart, std::string::npos);
    const size_t ledsOff = text.find("NIR LEDs off", scanStart);
    const size_t scanEnd = text.find("SCAN -> ", scanStart);
    ASSERT_NE(ledsOff, std::string::npos);
    ASSERT_NE(scanEnd, std::string::npos);
    EXPECT_LT(ledsOff, scanEnd);
    EXPECT_NE(text.find("NIR LEDs on", scanEnd), std::string::npos);
    EXPECT_TRUE(fs::exists(dir / "state" / "status.json"));
    // Every overlay frame is counted by how it was drawn.
    const std::string statusJson = readFile(dir / "state" / "status.json");
    EXPECT_TRUE(std::regex_search(statusJson, std::regex("\"overlay_frames_3d\": [1-9]")))
        << statusJson;
    EXPECT_TRUE(std::regex_search(statusJson, std::regex("\"overlay_frames_2d_fallback\": [1-9]")))
        << statusJson;
    // The resting hand's 3D frames are held steady by the vote over the frames before them.
    EXPECT_TRUE(std::regex_search(statusJson, std::regex("\"overlay_frames_steady\": [1-9]")))
        << statusJson;
    // The hand never moved: the skin scan still fits it.
    EXPECT_NE(statusJson.find("\"skin\": \"fits\""), std::string::npos) << statusJson;
    // Every scan checks the calibration; the simulator's is the truth.
    EXPECT_NE(statusJson.find("\"calibration\": \"holds\""), std::string::npos) << statusJson;
    EXPECT_TRUE(logHas("scan [0-9]+: skin model.*; calibration holds")) << readFile(log);
    // The scan was kept as a capture directory of the spec's format.
    auto capture = io::openCapture(dir / "state" / "last-scan");
    ASSERT_TRUE(capture.ok()) << capture.error().message;
    EXPECT_TRUE(capture->gray.has_value());
    EXPECT_EQ(capture->grayViews.size(), 2u);
}

TEST(Daemon, RescansAHandThatMovedOffItsSkinScanOnceItIsStillAgain) {
    const fs::path dir = scratchDir("daemon_rescan");
    const std::vector<std::string> argv = {
        (binaryDir() / "daemon" / "veinlightd").string(), "--config",
        (sourceDir() / "config" / "demo.toml").string(), "--set",
        "display.dir=" + (dir / "frames").string(), "--set", "log.dir=" + (dir / "log").string(),
        "--set", "metrics.state_dir=" + (dir / "state").string(), "--set", "schedule.still_ms=800",
        "--set", "schedule.rescan_s=3600", "--set", "schedule.rescan_after_move_s=1", "--set",
        "schedule.scan_timeout_ms=30000", "--set", "display.max_overlay_age_ms=1500", "--set",
        // A rest long enough for a scan and its decoding on a busy machine (10-15 s loaded).
        "sim.still_s=20", "--set", "sim.moving_s=1"};
    ChildProcess d(argv, dir, {});
    const fs::path log = dir / "log" / "veinlightd.log";
    // The first skin model, the hand moving off it, then a second skin model and the 3D veins
    // back after the move (rescan_s alone would have kept the 2D overlay for an hour).
    const auto after = [&](const std::string& text, size_t from, const char* pattern) {
        std::smatch m;
        const std::string rest = from < text.size() ? text.substr(from) : std::string();
        return std::regex_search(rest, m, std::regex(pattern))
                   ? from + static_cast<size_t>(m.position(0)) + static_cast<size_t>(m.length(0))
                   : std::string::npos;
    };
    size_t firstScan = std::string::npos, moved = std::string::npos;
    size_t rescan = std::string::npos, shown = std::string::npos;
    const bool ok = waitFor(
        [&] {
            const std::string text = readFile(log);
            firstScan = after(text, 0, "scan [0-9]+: skin model");
            if (firstScan == std::string::npos)
                return false;
            // Followed in 3D off the scan, or the 2D overlay once the tracker has lost the veins.
            moved = after(text, firstScan,
                          "the 3D veins follow the hand off its skin scan|the 2D overlay is "
                          "shown: the hand has moved");
            if (moved == std::string::npos)
                return false;
            rescan = after(text, moved, "scan [0-9]+: skin model");
            if (rescan == std::string::npos)
                return false;
            shown = after(text, rescan, "the 3D veins are shown");
            return shown != std::string::npos;
        },
        120s);
    d.signal(SIGTERM);
    const auto status = d.wait(5s);
    EXPECT_TRUE(ok) << "skin model " << (firstScan != std::string::npos) << ", moved "
                    << (moved != std::string::npos) << ", rescanned "
                    << (rescan != std::string::npos) << ", 3D again "
                    << (shown != std::string::npos) << "; log:\n"
                    << readFile(log);
    ASSERT_TRUE(status.has_value());
    EXPECT_EQ(*status, 0);

    // Frames followed off the scan are counted apart (metrics line `off_scan=`, every 2 s).
    const std::string followed = readFile(log);
    const size_t follow = after(followed, 0, "the 3D veins follow the hand off its skin scan");
    if (follow != std::string::npos) {
        EXPECT_NE(after(followed, follow, "tracked=[0-9]+ off_scan=[1-9]"), std::string::npos)
            << followed;
    }

    // No scan starts while the one before it is still on its way to a skin model: the moved
    // hand's skin stays stale until the new one is decoded, and rescan_after_move_s (1 s here)
    // is shorter than a decoding; scans piled up behind one another before.
    const std::string text = readFile(log);
    const std::regex start("-> SCAN: skin scan ([0-9]+)");
    int starts = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), start);
         it != std::sregex_iterator(); ++it) {
        ++starts;
        const int id = std::stoi((*it)[1].str());
        if (id < 2)
            continue;
        const std::string before = text.substr(0, static_cast<size_t>(it->position(0)));
        const std::string previous = "scan " + std::to_string(id - 1) + ": ";
        EXPECT_TRUE(
            std::regex_search(before, std::regex(previous + "(skin model|abandoned|decoding failed|"
                                                            "acquired but|dropped|frames missing|"
                                                            "not acquired)")))
            << "scan " << id << " began before scan " << id - 1 << " was decoded; log:\n"
            << text;
    }
    EXPECT_GE(starts, 2);
}

// A knocked device: the daemon is given the simulated rig's calibration with the right camera
// turned by 0.2 degree (about 8 px on its epipolar lines). The first skin scan finds it off; no
// 3D veins are shown after it, the 2D overlay through the scanned skin is, and the status says
// why.
TEST(Daemon, ACalibrationTheSkinScanFindsOffShowsNoVeinsIn3d) {
    const fs::path dir = scratchDir("daemon_calibration_off");
    // The true calibration of the demo's seed (calib.yaml and one NIR pair: a few seconds).
    auto sim =
        runProcess({(binaryDir() / "daemon" / "veinlight").string(), "simulate", "--kind", "hand",
                    "--seed", "1", "--no-gray", "--no-gt", "--out", (dir / "truth").string()},
                   dir);
    ASSERT_EQ(sim.status, 0) << sim.err;
    io::CalibFile calib;
    {
        auto truth = io::readCalibFile(dir / "truth" / "calib.yaml");
        ASSERT_TRUE(truth.ok()) << truth.error().message;
        calib = *truth;
    }
    ASSERT_TRUE(calib.leftToRight.has_value());
    cv::Matx33d turn;
    cv::Rodrigues(cv::Vec3d(0.2 * CV_PI / 180.0, 0, 0), turn); // about the right camera's centre
    calib.leftToRight =
        geometry::RigidTransform{turn * calib.leftToRight->R, turn * calib.leftToRight->t};
    const fs::path knocked = dir / "knocked.yaml";
    ASSERT_TRUE(io::writeCalibFile(knocked, calib).ok());

    std::vector<std::string> argv = {(binaryDir() / "daemon" / "veinlightd").string(), "--config",
                                     (sourceDir() / "config" / "demo.toml").string()};
    for (const std::string& setting :
         {"pipeline.calibration=" + knocked.string(), "display.dir=" + (dir / "frames").string(),
          "log.dir=" + (dir / "log").string(), "metrics.state_dir=" + (dir / "state").string(),
          std::string("metrics.interval_s=1"), std::string("schedule.still_ms=800"),
          std::string("schedule.scan_timeout_ms=30000"),
          std::string("display.max_overlay_age_ms=1500"), std::string("sim.still_s=600"),
          std::string("schedule.rescan_s=600"), std::string("metrics.record_scans=false")}) {
        argv.push_back("--set");
        argv.push_back(setting);
    }
    ChildProcess d(argv, dir, {});
    const fs::path log = dir / "log" / "veinlightd.log";
    const auto logHas = [&](const char* pattern) {
        return std::regex_search(readFile(log), std::regex(pattern));
    };
    const bool found = waitFor(
        [&] {
            return logHas("scan [0-9]+: the calibration does not hold: epipolar left-right: "
                          "median [0-9.]+ px > 1.000 px") &&
                   logHas("the 2D overlay is shown: the calibration does not hold");
        },
        90s);
    // A status file written after the verdict.
    std::this_thread::sleep_for(1500ms);
    d.signal(SIGTERM);
    const auto status = d.wait(5s);
    ASSERT_TRUE(found) << readFile(log);
    ASSERT_TRUE(status.has_value());
    EXPECT_EQ(*status, 0);
    EXPECT_TRUE(logHas("scan [0-9]+: skin model.*; calibration DOES NOT HOLD")) << readFile(log);
    EXPECT_FALSE(logHas("the 3D veins are shown")) << readFile(log);
    const std::string statusJson = readFile(dir / "state" / "status.json");
    EXPECT_NE(statusJson.find("\"calibration\": \"off\""), std::string::npos) << statusJson;
    EXPECT_NE(statusJson.find("\"overlay_frames_3d\": 0,"), std::string::npos) << statusJson;
    EXPECT_NE(statusJson.find("\"overlay_frames_tracked\": 0,"), std::string::npos) << statusJson;
    EXPECT_TRUE(std::regex_search(statusJson, std::regex("\"calibration_epipolar_px\": [2-9]")))
        << statusJson;

    // Restarted, it remembers (state_dir/calibration-check.json, for this calib.yaml): before
    // its first scan it shows nothing, not the 2D overlay through the working-distance plane.
    const std::string kept = readFile(dir / "state" / "calibration-check.json");
    EXPECT_NE(kept.find("\"holds\": false"), std::string::npos) << kept;
    fs::remove(log);
    ChildProcess again(argv, dir, {});
    const bool restored = waitFor(
        [&] {
            return logHas("the last skin scan found this calibration off") &&
                   logHas("nothing is shown: the calibration does not hold");
        },
        60s);
    again.signal(SIGTERM);
    const auto status2 = again.wait(5s);
    ASSERT_TRUE(restored) << readFile(log);
    ASSERT_TRUE(status2.has_value());
    EXPECT_EQ(*status2, 0);
    const std::string text = readFile(log);
    const size_t firstShown = text.find("worker: stereo: ");
    ASSERT_NE(firstShown, std::string::npos) << text;
    EXPECT_EQ(text.find("the 2D overlay is shown: no skin scan yet"), std::string::npos) << text;
    EXPECT_EQ(text.find("nothing is shown", firstShown), firstShown + 16) << text;
}

// A calib.yaml that is YAML but not a mapping (a wrong file under the right name) made the
// reader throw, and the daemon aborted at start (exit 134) until 2026-12-24. Now it runs with a
// blank projector and says which file is wrong, and stops cleanly.
TEST(Daemon, ACalibrationFileOfAnotherShapeLeavesTheProjectorBlankAndTheDaemonRunning) {
    const fs::path dir = scratchDir("daemon_calibration_shape");
    const fs::path calib = dir / "calib.yaml";
    std::ofstream(calib) << "%YAML:1.0\n---\n- 1\n- 2\n";
    NotifySocket notify(dir / "notify.sock");
    ChildProcess d({(binaryDir() / "daemon" / "veinlightd").string(), "--config",
                    (sourceDir() / "config" / "demo.toml").string(), "--set",
                    "pipeline.calibration=" + calib.string(), "--set",
                    "display.dir=" + (dir / "frames").string(), "--set",
                    "log.dir=" + (dir / "log").string(), "--set",
                    "metrics.state_dir=" + (dir / "state").string()},
                   dir, {{"NOTIFY_SOCKET", notify.path().string()}});
    ASSERT_TRUE(waitFor([&] { return notify.received("READY=1"); }, 30s)) << d.stderrText();
    const fs::path log = dir / "log" / "veinlightd.log";
    EXPECT_TRUE(waitFor(
        [&] {
            return readFile(log).find(calib.string() + ": not a YAML mapping") != std::string::npos;
        },
        5s))
        << readFile(log);
    EXPECT_TRUE(waitFor([&] { return readFile(log).find("mode BLANK") != std::string::npos; }, 5s))
        << readFile(log);
    ASSERT_TRUE(d.running());
    d.signal(SIGTERM);
    const auto status = d.wait(5s);
    ASSERT_TRUE(status.has_value());
    EXPECT_EQ(*status, 0);
}

TEST(Daemon, CheckConfigReportsLineAndExitsNonZero) {
    const fs::path dir = scratchDir("daemon_check");
    const fs::path bad = dir / "bad.toml";
    std::ofstream(bad) << "[display]\nbackend = \"png\"\n\n[nonsense]\nx = 1\n";
    auto r = runProcess(
        {(binaryDir() / "daemon" / "veinlightd").string(), "--check-config", bad.string()}, dir);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("bad.toml:4:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("nonsense"), std::string::npos) << r.err;

    auto ok = runProcess({(binaryDir() / "daemon" / "veinlightd").string(), "--check-config",
                          (sourceDir() / "config" / "veinlight.toml").string()},
                         dir);
    EXPECT_EQ(ok.status, 0) << ok.err;
}

TEST(Daemon, UnitFilePassesSystemdAnalyzeVerify) {
    if (std::system("command -v systemd-analyze >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "systemd-analyze is not installed";
    const fs::path dir = scratchDir("daemon_unit");
    std::string unit = readFile(sourceDir() / "systemd" / "veinlight.service");
    // Verify against the freshly built binary (the installed path does not exist here).
    unit = std::regex_replace(unit, std::regex("/usr/bin/veinlightd"),
                              (binaryDir() / "daemon" / "veinlightd").string());
    std::ofstream(dir / "veinlight.service") << unit;
    auto r = runProcess(
        {"/usr/bin/systemd-analyze", "verify", (dir / "veinlight.service").string()}, dir);
    EXPECT_EQ(r.status, 0) << r.out << r.err;
}

} // namespace
} // namespace vl::test
