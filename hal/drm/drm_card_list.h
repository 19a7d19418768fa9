// drm_card_list.h - the KMS cards of this machine with their connectors and modes (for
// `veinlight list-devices` and for errors that say what there is), and how display.card,
// display.connector and display.mode pick from them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <xf86drmMode.h>

#include "pipeline/base/expected.h"

namespace vl::hal {

struct DrmModeInfo {
    drmModeModeInfo mode{};
    bool preferred = false;
    [[nodiscard]] int width() const { return mode.hdisplay; }
    [[nodiscard]] int height() const { return mode.vdisplay; }
    [[nodiscard]] double refreshHz() const;
    [[nodiscard]] std::string text() const; // "1024x768@60.00"
};

struct DrmConnectorInfo {
    uint32_t id = 0;
    std::string name; // HDMI-A-1, Virtual-1
    bool connected = false;
    std::vector<DrmModeInfo> modes;
};

struct DrmCardInfo {
    std::string path;   // /dev/dri/card0
    std::string driver; // vc4, vkms, i915
    bool kms = false;   // has dumb buffers and connectors (not a render-only GPU)
    std::vector<DrmConnectorInfo> connectors;
};

// "HDMI-A-1": the kernel's name for a connector.
std::string drmConnectorName(uint32_t type, uint32_t typeId);

// Every /dev/dri/cardN that answers; connectors and modes as last probed by the kernel.
std::vector<DrmCardInfo> listDrmCards();
std::string drmCardSummary(const std::vector<DrmCardInfo>& cards);

// display.mode: "auto" = the preferred mode (else the first), "WxH" = the first of that size
// (the kernel lists the best rate first), "WxH@HZ" = the one whose rate is within 0.5 Hz.
Expected<DrmModeInfo> pickDrmMode(const DrmConnectorInfo& connector, const std::string& spec);

} // namespace vl::hal
