// v4l2_device_list.h - the V4L2 capture nodes of this machine, and how camera.left/right name
// one of them: by path (/dev/video0), card name ("vivid"), bus info ("platform:vivid-000") or
// node name ("vivid-000-vid-cap"), or empty for the first/second node that has a usable format.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/base/expected.h"

namespace vl::hal {

struct V4l2FormatInfo {
    uint32_t fourcc = 0;
    std::string description;
    bool convertible = false;       // veinlight turns it into gray
    std::vector<std::string> sizes; // "640x480", or "16x16-4096x2160" for a range
};

struct V4l2NodeInfo {
    std::string path;    // /dev/video0
    std::string name;    // the node's name in sysfs
    std::string card;    // VIDIOC_QUERYCAP card
    std::string driver;  // VIDIOC_QUERYCAP driver
    std::string busInfo; // VIDIOC_QUERYCAP bus_info
    bool multiplanar = false;
    bool usable = false; // streaming capture with at least one convertible format
    std::vector<V4l2FormatInfo> formats;

    [[nodiscard]] std::string label() const; // "/dev/video0 (vivid, platform:vivid-000)"
};

// Every video node that can capture, in /dev/videoN order. With `sizes`, each format also
// lists its frame sizes (for `veinlight list-devices`).
std::vector<V4l2NodeInfo> listV4l2Captures(bool sizes);

// The node `spec` names, or with an empty spec the `index`-th usable node. `key` (camera.left)
// names the config key in errors, which also list what there is.
Expected<V4l2NodeInfo> findV4l2Capture(const std::string& spec, int index, const std::string& key);

} // namespace vl::hal
