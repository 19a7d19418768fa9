// hil_env.cpp
#include "tests/hil/hil_env.h"

#include <cerrno>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <thread>
#include <unistd.h>

namespace vl::test::hil {

namespace fs = std::filesystem;

namespace {

std::string readLine(const fs::path& p) {
    std::ifstream in(p);
    std::string s;
    std::getline(in, s);
    return s;
}

bool writeText(const fs::path& p, const std::string& text) {
    std::ofstream out(p);
    out << text;
    out.flush();
    return static_cast<bool>(out);
}

fs::path gpioSimLine(unsigned offset) {
    const fs::path bank = "/sys/kernel/config/gpio-sim/hil/bank0";
    const std::string dev = readLine("/sys/kernel/config/gpio-sim/hil/dev_name");
    const std::string chip = readLine(bank / "chip_name");
    if (dev.empty() || chip.empty())
        return {};
    return fs::path("/sys/devices/platform") / dev / chip / ("sim_gpio" + std::to_string(offset));
}

} // namespace

std::string whyNotInsideVm() {
    const char* env = std::getenv("VEINLIGHT_HIL");
    if (!env || std::string(env) != "1")
        return "not inside the hil VM (VEINLIGHT_HIL is not 1): these tests need the virtual "
               "devices vivid, vimc, gpio-sim and vkms; run toolchain/test.d/hil.sh or "
               "tests/hil/run-in-vm.sh 'ctest --test-dir build -L hil'";
    std::error_code ec;
    for (const char* p : {"/sys/bus/platform/devices/vkms", "/sys/bus/platform/devices/vimc.0",
                          "/sys/kernel/config/gpio-sim/hil"})
        if (!fs::exists(p, ec))
            return std::string("VEINLIGHT_HIL=1 but ") + p + " is missing (a module did not load?)";
    return {};
}

bool insideVm() {
    return whyNotInsideVm().empty();
}

std::string videoNode(const std::string& name) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/sys/class/video4linux", ec))
        if (readLine(e.path() / "name") == name)
            return "/dev/" + e.path().filename().string();
    return {};
}

bool unbindPlatform(const std::string& driver, const std::string& device) {
    return writeText("/sys/bus/platform/drivers/" + driver + "/unbind", device);
}

bool bindPlatform(const std::string& driver, const std::string& device) {
    const bool ok = writeText("/sys/bus/platform/drivers/" + driver + "/bind", device);
    markDevicesInitialised();
    return ok;
}

bool platformBound(const std::string& driver, const std::string& device) {
    std::error_code ec;
    return fs::exists("/sys/bus/platform/drivers/" + driver + "/" + device, ec);
}

void markDevicesInitialised() {
    std::error_code ec;
    fs::create_directories("/run/udev/data", ec);
    for (const auto& e : fs::directory_iterator("/sys/dev/char", ec))
        writeText("/run/udev/data/c" + e.path().filename().string(), "I:1\n");
    // New nodes from devtmpfs are root-only; the tests may run as another user.
    for (const char* dir : {"/dev", "/dev/dri"})
        for (const auto& e : fs::directory_iterator(dir, ec)) {
            const std::string n = e.path().filename().string();
            if (n.rfind("video", 0) == 0 || n.rfind("media", 0) == 0 ||
                n.rfind("v4l-subdev", 0) == 0 || n.rfind("card", 0) == 0)
                ::chmod(e.path().c_str(), 0666);
        }
}

std::string gpioSimChipName() {
    return readLine("/sys/kernel/config/gpio-sim/hil/bank0/chip_name");
}

int gpioSimValue(unsigned offset) {
    const fs::path p = gpioSimLine(offset);
    if (p.empty())
        return -1;
    const std::string v = readLine(p / "value");
    return v.empty() ? -1 : std::stoi(v);
}

bool gpioSimPull(unsigned offset, bool up) {
    const fs::path p = gpioSimLine(offset);
    return !p.empty() && writeText(p / "pull", up ? "pull-up" : "pull-down");
}

bool setConnectorStatus(const std::string& connector, const std::string& status) {
    return writeText("/sys/class/drm/card0-" + connector + "/status", status);
}

CrcReader::CrcReader() {
    open();
}

void CrcReader::open() {
    if (fd_ >= 0)
        ::close(fd_);
    fd_ = -1;
    const std::string dir = "/sys/kernel/debug/dri/0/crtc-0/crc";
    if (!writeText(dir + "/control", "auto"))
        return;
    // Opening the data file starts the capture; the kernel keeps 128 entries and stops adding
    // when a slow reader lets them overflow, so read often (newest() after every flip).
    fd_ = ::open((dir + "/data").c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
}

CrcReader::~CrcReader() {
    if (fd_ >= 0)
        ::close(fd_);
}

std::optional<std::pair<uint64_t, uint32_t>> CrcReader::newest() {
    char buf[4096];
    for (;;) {
        const ssize_t n = ::read(fd_, buf, sizeof buf);
        if (n < 0 && errno == EOVERFLOW) {
            open(); // the kernel stopped capturing: start again
            continue;
        }
        if (n <= 0)
            break;
        // Each entry is "0x<frame> 0x<crc>\n" followed by a NUL byte.
        for (ssize_t i = 0; i < n; ++i)
            if (buf[i] != '\0')
                pending_.push_back(buf[i]);
    }
    size_t nl;
    while ((nl = pending_.find('\n')) != std::string::npos) {
        const std::string line = pending_.substr(0, nl);
        pending_.erase(0, nl + 1);
        // "0x00000162 0x670e5e2b": frame counter, then the CRC.
        char* end = nullptr;
        const uint64_t frame = std::strtoull(line.c_str(), &end, 0);
        if (end == line.c_str())
            continue;
        char* end2 = nullptr;
        const auto crc = static_cast<uint32_t>(std::strtoul(end, &end2, 0));
        if (end2 != end)
            newest_ = std::make_pair(frame, crc);
    }
    return newest_;
}

bool waitFor(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
        if (condition())
            return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return condition();
}

} // namespace vl::test::hil
