// veinlightd on the real backends in the VM: two V4L2 cameras (vivid-000 single-planar and
// vivid-001 multi-planar, free-running), the LEDs on gpio-sim, the projector on vkms. It must
// reach READY, flip frames at the refresh rate, switch the LED line with the modes, blank the
// projector while the cameras are unbound and come back by itself when they are bound again,
// and exit 0 on SIGTERM.
#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <signal.h>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hal/io/calib_file.h"
#include "tests/hil/hil_env.h"
#include "tests/support/notify_socket.h"
#include "tests/support/process.h"
#include "tests/support/test_support.h"

namespace vl::test::hil {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// A plausible rig for 640x480 cameras and the 1024x768 vkms projector: the daemon needs a
// calibration to leave BLANK (and so to switch modes); what it contains does not matter here.
void writeCalibration(const fs::path& path) {
    geometry::Rig rig;
    rig.left.K = cv::Matx33d(800, 0, 320, 0, 800, 240, 0, 0, 1);
    rig.left.dist = {0, 0, 0, 0, 0};
    rig.left.size = {640, 480};
    rig.right = rig.left;
    rig.leftToRight.t = {-60, 0, 0};
    geometry::CameraModel projector;
    projector.K = cv::Matx33d(1400, 0, 512, 0, 1400, 384, 0, 0, 1);
    projector.dist = {0, 0, 0, 0, 0};
    projector.size = {1024, 768};
    rig.projector = projector;
    rig.leftToProjector = geometry::RigidTransform{cv::Matx33d::eye(), {-30, 0, 0}};
    ASSERT_TRUE(io::writeRig(path, rig));
}

size_t countOf(const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1))
        ++n;
    return n;
}

nlohmann::json readStatus(const fs::path& state) {
    auto j = nlohmann::json::parse(readFile(state / "status.json"), nullptr, false);
    return j.is_discarded() ? nlohmann::json::object() : j;
}

TEST(DaemonHil, RunsOnRealDriversSurvivesUnbindAndStopsCleanly) {
    VL_REQUIRE_HIL();
    const fs::path dir = scratchDir("daemon_hil");
    writeCalibration(dir / "calib.yaml");
    NotifySocket notify(dir / "notify.sock");
    const std::vector<std::string> argv = {
        (binaryDir() / "daemon" / "veinlightd").string(), "--config",
        (sourceDir() / "config" / "veinlight.toml").string(), "--set", "camera.backend=v4l2",
        "--set", "camera.left=vivid-000-vid-cap", "--set", "camera.right=platform:vivid-001",
        "--set", "camera.width=640", "--set", "camera.height=480", "--set", "camera.sync=free",
        "--set", "gpio.chip=veinlight-hil", "--set", "gpio.nir_leds=NIR_LEDS", "--set",
        "display.backend=kms", "--set", "pipeline.calibration=" + (dir / "calib.yaml").string(),
        // Free-running cameras are not in step: pair what is close.
        "--set", "pipeline.pair_tolerance_ms=100", "--set",
        "pipeline.budget_ms=500", // the VM is 10-16 times slower than the host
        "--set", "schedule.still_ms=500", "--set", "schedule.scan_timeout_ms=1500", "--set",
        "log.dir=" + (dir / "log").string(), "--set", "log.journal=off", "--set",
        "metrics.state_dir=" + (dir / "state").string(), "--set", "metrics.interval_s=1"};
    const auto started = std::chrono::steady_clock::now();
    ChildProcess d(argv, dir, {{"NOTIFY_SOCKET", notify.path().string()}});

    // The LED line, sampled through gpio-sim while the daemon runs.
    std::atomic<bool> sampling{true};
    std::atomic<int> ledHigh{0}, ledLowAfterHigh{0}, ledHighAgain{0};
    std::thread sampler([&] {
        while (sampling) {
            const int v = gpioSimValue(0);
            if (v == 1 && ledLowAfterHigh > 0)
                ++ledHighAgain;
            if (v == 1)
                ++ledHigh;
            if (v == 0 && ledHigh > 0)
                ++ledLowAfterHigh;
            std::this_thread::sleep_for(10ms);
        }
    });
    struct Join {
        std::atomic<bool>& flag;
        std::thread& t;
        ~Join() {
            flag = false;
            if (t.joinable())
                t.join();
        }
    } join{sampling, sampler};

    const fs::path log = dir / "log" / "veinlightd.log";
    // The daemon sends STATUS= every metrics period; a notify socket nobody reads fills up
    // (ten datagrams) and then blocks the daemon's main loop in sd_notify(), as systemd would
    // not. Every wait below reads it.
    const auto waitWhileReading = [&](const std::function<bool()>& condition,
                                      std::chrono::milliseconds timeout) {
        return waitFor(
            [&] {
                (void)notify.messages();
                return condition();
            },
            timeout);
    };
    ASSERT_TRUE(waitFor([&] { return notify.received("READY=1"); }, 60s))
        << "no READY=1; log:\n"
        << readFile(log) << "\nstderr:\n"
        << d.stderrText();
    const double readyS =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::printf("READY after %.1f s\n", readyS);

    // Flips steadily. vkms runs at 60 Hz, but the emulated CPU (10-16 times slower than the
    // host, shared with the worker) lets the output thread take only every 2nd-4th refresh,
    // fewer during skin scans (pattern rendering): the kms tests check the vblank pacing itself.
    double bestHz = 0;
    waitWhileReading(
        [&] {
            bestHz = std::max(bestHz, readStatus(dir / "state").value("display_refresh_hz", 0.0));
            return bestHz > 40;
        },
        20s);
    std::printf("display: up to %.1f flips/s\n", bestHz);
    EXPECT_GT(bestHz, 10.0) << readFile(dir / "state" / "status.json");
    EXPECT_EQ(readStatus(dir / "state").value("display_errors", -1), 0);

    // The modes switch the LED line: on, off for a skin scan, on again.
    ASSERT_TRUE(waitWhileReading([&] { return ledHighAgain > 0; }, 30s))
        << "LED line high " << ledHigh << ", low after " << ledLowAfterHigh << "; log:\n"
        << readFile(log);
    // The log says the same (it is written asynchronously, so it may lag a little).
    EXPECT_TRUE(waitWhileReading(
        [&] {
            const std::string text = readFile(log);
            const size_t scan = text.find("-> SCAN");
            return scan != std::string::npos &&
                   text.find("NIR LEDs off", scan > 200 ? scan - 200 : 0) != std::string::npos &&
                   text.find("NIR LEDs on", scan) != std::string::npos;
        },
        5s))
        << readFile(log);

    // Both cameras go away (vivid.0 holds both instances): blank at once, keep running.
    ASSERT_TRUE(unbindPlatform("vivid", "vivid.0"));
    ASSERT_TRUE(waitWhileReading(
        [&] { return readFile(log).find("-> BLANK (device lost)") != std::string::npos; }, 10s))
        << readFile(log);
    EXPECT_NE(readFile(log).find("the device is gone"), std::string::npos)
        << "the error says the device is gone";
    waitWhileReading([] { return false; }, 2s); // a few restart attempts with back-off
    ASSERT_TRUE(d.running()) << "the daemon died with its cameras; stderr:\n" << d.stderrText();
    EXPECT_EQ(readStatus(dir / "state").value("mode", ""), "BLANK");
    EXPECT_EQ(readStatus(dir / "state").value("blank_reason", ""), "device lost");

    ASSERT_TRUE(bindPlatform("vivid", "vivid.0"));
    ASSERT_TRUE(waitWhileReading(
        [&] {
            const std::string text = readFile(log);
            return countOf(text, "frames flowing again") >= 2;
        },
        30s))
        << readFile(log);
    ASSERT_TRUE(waitWhileReading(
        [&] {
            const std::string m = readStatus(dir / "state").value("mode", "");
            return m == "NIR" || m == "SCAN";
        },
        15s))
        << readFile(dir / "state" / "status.json");

    const auto t0 = std::chrono::steady_clock::now();
    d.signal(SIGTERM);
    const auto exit = d.wait(10s);
    const double stopS =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(exit.has_value()) << "no exit within 10 s of SIGTERM";
    EXPECT_EQ(*exit, 0) << d.stderrText();
    std::printf("exit %d, %.2f s after SIGTERM\n", *exit, stopS);
    EXPECT_LT(stopS, 5.0) << "2 s on the device; the VM is much slower";
    EXPECT_TRUE(notify.received("STOPPING=1"));
    EXPECT_EQ(gpioSimValue(0), 0) << "the LEDs are off after the daemon stopped";

    const std::string text = readFile(log);
    std::smatch m;
    const std::regex metrics("metrics: [^\n]*");
    std::string lastMetrics;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), metrics);
         it != std::sregex_iterator(); ++it)
        lastMetrics = it->str();
    std::printf("%s\n", lastMetrics.c_str());
}

TEST(DaemonHil, AMissingDeviceAtStartIsNamedAndRetried) {
    VL_REQUIRE_HIL();
    const fs::path dir = scratchDir("daemon_hil_missing");
    writeCalibration(dir / "calib.yaml");
    ChildProcess d({(binaryDir() / "daemon" / "veinlightd").string(),
                    "--config",
                    (sourceDir() / "config" / "veinlight.toml").string(),
                    "--set",
                    "camera.backend=v4l2",
                    "--set",
                    "camera.left=/dev/video42",
                    "--set",
                    "camera.width=640",
                    "--set",
                    "camera.height=480",
                    "--set",
                    "camera.sync=free",
                    "--set",
                    "gpio.chip=veinlight-hil",
                    "--set",
                    "pipeline.calibration=" + (dir / "calib.yaml").string(),
                    "--set",
                    "log.dir=" + (dir / "log").string(),
                    "--set",
                    "log.journal=off",
                    "--set",
                    "metrics.state_dir=" + (dir / "state").string(),
                    "--set",
                    "metrics.interval_s=0.5"},
                   dir);
    const fs::path log = dir / "log" / "veinlightd.log";
    ASSERT_TRUE(waitFor([&] { return countOf(readFile(log), "cannot start:") >= 2; }, 20s))
        << readFile(log);
    const std::string text = readFile(log);
    EXPECT_NE(text.find("camera.left \"/dev/video42\": no such V4L2 capture device"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("vivid-000-vid-cap"), std::string::npos) << "lists what there is";
    ASSERT_TRUE(waitFor([&] { return fs::exists(dir / "state" / "status.json"); }, 5s));
    EXPECT_NE(readStatus(dir / "state").value("problem", "").find("/dev/video42"),
              std::string::npos);
    EXPECT_TRUE(d.running()) << "the service stays up";
    d.signal(SIGTERM);
    const auto exit = d.wait(10s);
    ASSERT_TRUE(exit.has_value());
    EXPECT_EQ(*exit, 0);
}

} // namespace
} // namespace vl::test::hil

namespace vl::test::hil {
namespace {

// What a service engineer sees to fill in the config: every virtual device, named as the
// config names it.
TEST(CliHil, ListDevicesShowsTheVirtualRig) {
    VL_REQUIRE_HIL();
    const fs::path dir = scratchDir("cli_hil_list");
    auto text = runProcess({(binaryDir() / "daemon" / "veinlight").string(), "list-devices"}, dir);
    ASSERT_EQ(text.status, 0) << text.err;
    std::printf("%s\n", text.out.c_str());
    for (const char* expected :
         {"\"platform/vimc.0 Sensor B\"", "node \"vivid-000-vid-cap\"",
          "bus \"platform:vivid-001\"", "multi-planar", "GREY", "label \"veinlight-hil\"",
          "NIR_LEDS", "CAM_TRIGGER", "Virtual-1  connected", "1024x768@60.00 (preferred)"})
        EXPECT_NE(text.out.find(expected), std::string::npos) << "missing: " << expected;

    auto json = runProcess(
        {(binaryDir() / "daemon" / "veinlight").string(), "list-devices", "--json"}, dir);
    ASSERT_EQ(json.status, 0) << json.err;
    const auto j = nlohmann::json::parse(json.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << json.out;
    EXPECT_EQ(j["libcamera"].size(), 1u);
    EXPECT_GE(j["v4l2"].size(), 2u);
    EXPECT_EQ(j["gpio"].size(), 1u);
    ASSERT_EQ(j["drm"].size(), 1u);
    EXPECT_TRUE(j["drm"][0]["kms"].get<bool>());
}

} // namespace
} // namespace vl::test::hil
