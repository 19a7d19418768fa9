// hil_env.h - what the hil tests know about the VM of tests/hil/run-in-vm.sh: how to tell they
// run in it, where its virtual devices are (looked up by name, not by number), and how to
// unplug and replug them.
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace vl::test::hil {

// VEINLIGHT_HIL=1 (set by the harness) and the virtual devices present.
bool insideVm();
std::string whyNotInsideVm();

// /dev/videoN of the V4L2 node whose sysfs name is `name` ("vivid-000-vid-cap",
// "Raw Capture 0"), or "" if there is none.
std::string videoNode(const std::string& name);

// Unbinds / binds a platform device from its driver through sysfs ("vivid", "vivid.0").
bool unbindPlatform(const std::string& driver, const std::string& device);
bool bindPlatform(const std::string& driver, const std::string& device);
bool platformBound(const std::string& driver, const std::string& device);

// There is no udevd in the VM: gives every character device the udev database entry that
// libcamera looks for (devices that reappear after a rebind need it again).
void markDevicesInitialised();

// gpio-sim: the level a consumer drives on `offset` of the "veinlight-hil" chip (sysfs
// sim_gpioN/value), and the pull an input would read. -1 when not found.
int gpioSimValue(unsigned offset);
bool gpioSimPull(unsigned offset, bool up);
std::string gpioSimChipName(); // gpiochipN of the veinlight-hil chip

// vkms: forces the connector off (unplugged) or back to detection, through sysfs status.
bool setConnectorStatus(const std::string& connector, const std::string& status);

// The CRC of what vkms composed, per frame, from debugfs (crtc-0 of DRM minor 0).
class CrcReader {
public:
    CrcReader();
    ~CrcReader();
    CrcReader(const CrcReader&) = delete;
    CrcReader& operator=(const CrcReader&) = delete;
    [[nodiscard]] bool ok() const { return fd_ >= 0; }
    // The newest (frame, crc) pair read so far, after reading what is pending.
    std::optional<std::pair<uint64_t, uint32_t>> newest();

private:
    void open();
    int fd_ = -1;
    std::string pending_;
    std::optional<std::pair<uint64_t, uint32_t>> newest_;
};

bool waitFor(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

} // namespace vl::test::hil

#define VL_REQUIRE_HIL()                                                                           \
    if (!::vl::test::hil::insideVm())                                                              \
    GTEST_SKIP() << ::vl::test::hil::whyNotInsideVm()
