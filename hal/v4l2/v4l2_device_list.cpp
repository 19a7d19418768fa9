// v4l2_device_list.cpp
#include "hal/v4l2/v4l2_device_list.h"

#include <algorithm>
#include <cerrno>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <linux/videodev2.h>
#include <sys/ioctl.h>

#include "hal/core/unique_fd.h"
#include "hal/v4l2/v4l2_formats.h"

namespace vl::hal {

namespace {

int xioctl(int fd, unsigned long request, void* arg) {
    int r;
    do
        r = ::ioctl(fd, request, arg);
    while (r < 0 && errno == EINTR);
    return r;
}

std::string cstr(const uint8_t* s, size_t n) {
    const auto* c = reinterpret_cast<const char*>(s);
    return std::string(c, strnlen(c, n));
}

std::string sysfsName(const std::string& node) {
    std::ifstream in("/sys/class/video4linux/" + node + "/name");
    std::string name;
    std::getline(in, name);
    return name;
}

std::vector<std::string> frameSizes(int fd, uint32_t fourcc) {
    std::vector<std::string> out;
    v4l2_frmsizeenum fs{};
    fs.pixel_format = fourcc;
    for (fs.index = 0; xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &fs) == 0; ++fs.index) {
        if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
            out.push_back(std::to_string(fs.discrete.width) + "x" +
                          std::to_string(fs.discrete.height));
        } else {
            out.push_back(std::to_string(fs.stepwise.min_width) + "x" +
                          std::to_string(fs.stepwise.min_height) + "-" +
                          std::to_string(fs.stepwise.max_width) + "x" +
                          std::to_string(fs.stepwise.max_height));
            break;
        }
    }
    return out;
}

std::vector<std::string> videoNodes() {
    std::vector<std::pair<int, std::string>> nodes;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/dev", ec)) {
        const std::string n = e.path().filename().string();
        if (n.rfind("video", 0) == 0 && n.size() > 5 &&
            std::all_of(n.begin() + 5, n.end(), [](char c) { return c >= '0' && c <= '9'; }))
            nodes.emplace_back(std::stoi(n.substr(5)), n);
    }
    std::sort(nodes.begin(), nodes.end());
    std::vector<std::string> out;
    for (auto& [num, n] : nodes)
        out.push_back(n);
    return out;
}

std::string listing(const std::vector<V4l2NodeInfo>& nodes) {
    if (nodes.empty())
        return "no V4L2 capture device here";
    std::string s = "V4L2 capture devices here:";
    for (const V4l2NodeInfo& n : nodes)
        s += " " + n.label() + (n.usable ? "" : " [no usable format]") + ";";
    s.pop_back();
    return s;
}

} // namespace

std::string V4l2NodeInfo::label() const {
    return path + " (" + (name.empty() ? card : name) + ", " + busInfo + ")";
}

std::vector<V4l2NodeInfo> listV4l2Captures(bool sizes) {
    std::vector<V4l2NodeInfo> out;
    for (const std::string& node : videoNodes()) {
        const std::string path = "/dev/" + node;
        UniqueFd fd(::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
        if (!fd)
            continue;
        v4l2_capability cap{};
        if (xioctl(fd.get(), VIDIOC_QUERYCAP, &cap) < 0)
            continue;
        const uint32_t caps =
            (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
        const bool single = caps & V4L2_CAP_VIDEO_CAPTURE;
        const bool multi = caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE;
        if (!single && !multi)
            continue;
        V4l2NodeInfo info;
        info.path = path;
        info.name = sysfsName(node);
        info.card = cstr(cap.card, sizeof cap.card);
        info.driver = cstr(cap.driver, sizeof cap.driver);
        info.busInfo = cstr(cap.bus_info, sizeof cap.bus_info);
        info.multiplanar = !single;
        v4l2_fmtdesc fd2{};
        fd2.type = single ? V4L2_BUF_TYPE_VIDEO_CAPTURE : V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE;
        for (fd2.index = 0; xioctl(fd.get(), VIDIOC_ENUM_FMT, &fd2) == 0; ++fd2.index) {
            V4l2FormatInfo f;
            f.fourcc = fd2.pixelformat;
            f.description = cstr(fd2.description, sizeof fd2.description);
            f.convertible = v4l2Layout(fd2.pixelformat, 64, 64, 0).has_value();
            if (sizes)
                f.sizes = frameSizes(fd.get(), fd2.pixelformat);
            info.usable = info.usable || (f.convertible && (caps & V4L2_CAP_STREAMING));
            info.formats.push_back(std::move(f));
        }
        out.push_back(std::move(info));
    }
    return out;
}

Expected<V4l2NodeInfo> findV4l2Capture(const std::string& spec, int index, const std::string& key) {
    const std::vector<V4l2NodeInfo> nodes = listV4l2Captures(false);
    const std::string what = key + (spec.empty() ? "" : " \"" + spec + "\"");
    if (spec.empty()) {
        int seen = 0;
        for (const V4l2NodeInfo& n : nodes)
            if (n.usable && seen++ == index)
                return n;
        return Error::failed(what + ": empty, so the " + (index == 0 ? "first" : "second") +
                             " usable V4L2 capture device is meant, but there " +
                             (seen == 1 ? "is only one" : "are " + std::to_string(seen)) + " (" +
                             listing(nodes) + ")");
    }
    std::vector<const V4l2NodeInfo*> matches;
    for (const V4l2NodeInfo& n : nodes)
        if (n.path == spec || n.card == spec || n.busInfo == spec || n.name == spec)
            matches.push_back(&n);
    if (matches.empty()) {
        std::error_code ec;
        if (spec.front() == '/' && std::filesystem::exists(spec, ec))
            return Error::failed(what + ": exists but is not a V4L2 capture device (" +
                                 listing(nodes) + ")");
        return Error::failed(what + ": no such V4L2 capture device (" + listing(nodes) + ")");
    }
    if (matches.size() > 1) {
        std::string s = what + ": names " + std::to_string(matches.size()) + " devices (";
        for (const V4l2NodeInfo* n : matches)
            s += n->label() + ", ";
        s.resize(s.size() - 2);
        return Error::badInput(s + "); use the path, the bus info or the node name");
    }
    if (!matches.front()->usable)
        return Error::failed(what + ": " + matches.front()->label() +
                             " has no format veinlight can turn into gray");
    return *matches.front();
}

} // namespace vl::hal
