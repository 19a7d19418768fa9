// yaml_file.cpp - see yaml_file.h.
#include "hal/io/yaml_file.h"

#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>

namespace vl::io {

namespace {
constexpr std::string_view kUtf8ByteOrderMark("\xEF\xBB\xBF", 3);
} // namespace

Status openYamlMapping(const std::filesystem::path& path, cv::FileStorage& fs) {
    const std::string file = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        return Error::badInput(file + ": file not found");
    // The largest file the device reads this way is a classifier model (tens of KiB).
    constexpr uintmax_t kMaxBytes = uintmax_t{64} << 20U;
    if (const uintmax_t bytes = std::filesystem::file_size(path, ec); !ec && bytes > kMaxBytes)
        return Error::badInput(file + ": " + std::to_string(bytes >> 20U) +
                               " MiB, larger than any YAML file this reads (64 MiB)");
    std::string text;
    {
        std::ifstream in(path, std::ios::binary);
        if (!in)
            return Error::badInput(file + ": cannot be opened");
        std::ostringstream all;
        all << in.rdbuf();
        text = std::move(all).str();
    }
    // A UTF-8 byte order mark (what some Windows editors put first) is not YAML to OpenCV.
    if (text.starts_with(kUtf8ByteOrderMark))
        text.erase(0, kUtf8ByteOrderMark.size());
    try {
        if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY |
                               cv::FileStorage::FORMAT_YAML))
            return Error::badInput(file + ": cannot be read as OpenCV YAML");
        const cv::FileNode top = fs.root();
        if (top.isNone() || (top.isMap() && top.size() == 0))
            return Error::badInput(file + ": holds no nodes");
        if (!top.isMap())
            return Error::badInput(file + ": not a YAML mapping of named nodes");
    } catch (const cv::Exception& e) {
        return Error::badInput(file + ": malformed YAML: " + e.err);
    }
    return {};
}

} // namespace vl::io
