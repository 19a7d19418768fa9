// tar_reader.h - reads a .tar.gz back for the tests: gunzip with zlib, walk the ustar headers.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <zlib.h>

namespace vl::test {

// name -> contents; an empty map if the file is not a readable .tar.gz.
inline std::map<std::string, std::string> readTarGz(const std::filesystem::path& path) {
    std::map<std::string, std::string> files;
    gzFile gz = gzopen(path.c_str(), "rb");
    if (gz == nullptr)
        return files;
    std::string tar;
    char buf[65536];
    int n = 0;
    while ((n = gzread(gz, buf, sizeof buf)) > 0)
        tar.append(buf, static_cast<size_t>(n));
    gzclose(gz);
    size_t at = 0;
    while (at + 512 <= tar.size()) {
        const char* h = tar.data() + at;
        if (h[0] == '\0')
            break; // the end-of-archive blocks
        const std::string name(h, strnlen(h, 100));
        const std::string prefix(h + 345, strnlen(h + 345, 155));
        const size_t size = std::strtoull(std::string(h + 124, 12).c_str(), nullptr, 8);
        const std::string full = prefix.empty() ? name : prefix + "/" + name;
        files[full] = tar.substr(at + 512, size);
        at += 512 + (size + 511) / 512 * 512;
    }
    return files;
}

} // namespace vl::test
