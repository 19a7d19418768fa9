// openYamlMapping: what every OpenCV YAML reader of the device opens its file with.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "hal/io/yaml_file.h"
#include "tests/support/test_support.h"

namespace vl::io {
namespace {

namespace fs = std::filesystem;

std::string messageOf(const fs::path& path) {
    cv::FileStorage storage;
    const auto s = openYamlMapping(path, storage);
    return s ? std::string("ok") : s.error().message;
}

TEST(YamlFile, OpensAMappingAndNamesTheFileOtherwise) {
    const fs::path dir = test::scratchDir("yaml_file");
    const auto write = [&](const char* name, const std::string& text) {
        std::ofstream(dir / name, std::ios::binary) << text;
        return dir / name;
    };
    EXPECT_EQ(messageOf(write("good.yaml", "%YAML:1.0\n---\ncols: 9\n")), "ok");
    EXPECT_EQ(messageOf(write("bom.yaml", "\xEF\xBB\xBF%YAML:1.0\r\n---\r\ncols: 9\r\n")), "ok");
    EXPECT_EQ(messageOf(dir / "absent.yaml"), (dir / "absent.yaml").string() + ": file not found");
    EXPECT_EQ(messageOf(dir), dir.string() + ": is a directory, not a file");
    EXPECT_EQ(messageOf(write("list.yaml", "%YAML:1.0\n---\n- 1\n")),
              (dir / "list.yaml").string() + ": not a YAML mapping of named nodes");
    EXPECT_EQ(messageOf(write("empty.yaml", "%YAML:1.0\n---\n")),
              (dir / "empty.yaml").string() + ": holds no nodes");
    EXPECT_NE(messageOf(write("broken.yaml", "%YAML:1.0\n---\na: [1, 2\n")).find("broken.yaml"),
              std::string::npos);
    // Not read into memory at all: a file far larger than any calibration or model.
    const fs::path big = write("big.yaml", "");
    fs::resize_file(big, uintmax_t{65} << 20U); // sparse: no disk space
    EXPECT_EQ(messageOf(big),
              big.string() + ": 65 MiB, larger than the 64 MiB such a file may have");
}

} // namespace
} // namespace vl::io
