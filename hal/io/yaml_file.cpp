// yaml_file.cpp - see yaml_file.h.
#include "hal/io/yaml_file.h"

#include <opencv2/core.hpp>

namespace vl::io {

Status openYamlMapping(const std::filesystem::path& path, cv::FileStorage& fs) {
    const std::string file = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        return Error::badInput(file + ": file not found");
    try {
        if (!fs.open(file, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML))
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
