// TarGzWriter: archives that the system's tar reads back, long names split into ustar's
// prefix, sizes and padding right.
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "daemon/cli/tar_gz_writer.h"
#include "tests/cli/tar_reader.h"
#include "tests/support/test_support.h"

namespace vl::cli {
namespace {

namespace fs = std::filesystem;

void writeBytes(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
}

TEST(TarGzWriter, RoundTripsFilesOfEverySize) {
    const fs::path dir = test::scratchDir("tar_gz_round_trip");
    TarGzWriter w;
    std::map<std::string, std::string> expected;
    for (size_t size : {0U, 1U, 511U, 512U, 513U, 200000U}) {
        std::string bytes(size, '\0');
        for (size_t i = 0; i < size; ++i)
            bytes[i] = static_cast<char>(i * 7 + size);
        const std::string name = "top/f" + std::to_string(size) + ".bin";
        ASSERT_TRUE(w.add(name, bytes, 1700000000));
        expected[name] = bytes;
    }
    // 150 characters: needs the prefix field.
    const std::string longName =
        "top/" + std::string(80, 'd') + "/" + std::string(60, 'f') + ".txt";
    ASSERT_TRUE(w.add(longName, "long", 1700000000));
    expected[longName] = "long";
    auto bytes = w.finish();
    ASSERT_TRUE(bytes) << bytes.error().message;
    writeBytes(dir / "a.tar.gz", *bytes);
    EXPECT_EQ(test::readTarGz(dir / "a.tar.gz"), expected);
    EXPECT_FALSE(w.add("top/late", "x", 0)) << "adding after finish() must fail";
}

TEST(TarGzWriter, SystemTarExtractsIt) {
    const fs::path dir = test::scratchDir("tar_gz_system_tar");
    TarGzWriter w;
    const std::string longName = "top/" + std::string(120, 'd') + "/file.txt";
    ASSERT_TRUE(w.add("top/a.txt", "alpha\n", 1700000000));
    ASSERT_TRUE(w.add(longName, "beta\n", 1700000000));
    auto bytes = w.finish();
    ASSERT_TRUE(bytes);
    writeBytes(dir / "a.tar.gz", *bytes);
    const std::string cmd =
        "tar -xzf '" + (dir / "a.tar.gz").string() + "' -C '" + dir.string() + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream a(dir / "top/a.txt"), b(dir / longName);
    std::string sa, sb;
    std::getline(a, sa);
    std::getline(b, sb);
    EXPECT_EQ(sa, "alpha");
    EXPECT_EQ(sb, "beta");
}

TEST(TarGzWriter, RejectsNamesUstarCannotHold) {
    TarGzWriter w;
    EXPECT_FALSE(w.add("/absolute", "x", 0));
    EXPECT_FALSE(w.add(std::string(300, 'x'), "x", 0));
}

} // namespace
} // namespace vl::cli
