// yaml_file.cpp - see yaml_file.h.
#include "hal/io/yaml_file.h"

#include <string>

#include <opencv2/core.hpp>

#include "hal/io/file_bytes.h"

namespace vl::io {

Status openYamlMapping(const std::filesystem::path& path, cv::FileStorage& fs) {
    const std::string file = path.string();
    // The largest file the device reads this way is a classifier model (tens of KiB).
    auto read = readFileBytes(path, uintmax_t{64} << 20U);
    if (!read)
        return read.error();
    // A UTF-8 byte order mark is not YAML to OpenCV.
    const std::string text(withoutByteOrderMark(*read));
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
