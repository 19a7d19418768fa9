// PLY writing and reading: both encodings round-trip, foreign files with extra properties and
// elements are read, and damaged files are refused with the file named.
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "hal/io/ply_file.h"
#include "tests/support/test_support.h"

namespace vl::io {
namespace {

std::vector<cv::Point3f> somePoints() {
    std::vector<cv::Point3f> p;
    for (int i = 0; i < 1000; ++i)
        p.emplace_back(0.001f * i - 0.37f, -12.5f + 0.25f * static_cast<float>(i % 7),
                       350.0f + 1e-3f * static_cast<float>(i * i % 97));
    p.emplace_back(1e-7f, -3.4e12f, 123456.789f);
    return p;
}

TEST(PlyFile, RoundTripsBothEncodingsExactly) {
    const auto dir = test::scratchDir("ply_round_trip");
    const auto points = somePoints();
    for (const PlyFormat f : {PlyFormat::BinaryLittleEndian, PlyFormat::Ascii}) {
        const auto path = dir / (f == PlyFormat::Ascii ? "a.ply" : "b.ply");
        ASSERT_TRUE(writePly(path, points, f, "a comment\nwith a newline").ok());
        auto back = readPly(path);
        ASSERT_TRUE(back.ok()) << back.error().message;
        ASSERT_EQ(back->size(), points.size());
        for (size_t i = 0; i < points.size(); ++i)
            ASSERT_EQ(std::memcmp(&(*back)[i], &points[i], sizeof(cv::Point3f)), 0) << i;
    }
    const std::string bin = formatPly(points);
    EXPECT_EQ(bin.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
    EXPECT_NE(bin.find("element vertex 1001\nproperty float x\nproperty float y\n"
                       "property float z\nend_header\n"),
              std::string::npos);
    EXPECT_EQ(formatPly({}, PlyFormat::Ascii).find("element vertex 0\n") != std::string::npos,
              true);
    auto empty = parsePly(formatPly({}), "empty.ply");
    ASSERT_TRUE(empty.ok());
    EXPECT_TRUE(empty->empty());
}

TEST(PlyFile, ReadsForeignLayouts) {
    // Normals and colours beside x y z, double coordinates, a face list after the vertices.
    std::string ascii = "ply\nformat ascii 1.0\ncomment other tool\nelement vertex 2\n"
                        "property double x\nproperty double y\nproperty double z\n"
                        "property float nx\nproperty uchar red\nelement face 1\n"
                        "property list uchar int vertex_indices\nend_header\n"
                        "1.5 2.5 3.5 0.1 255\n-1 -2 -3 0.2 0\n3 0 1 1\n";
    auto a = parsePly(ascii, "a.ply");
    ASSERT_TRUE(a.ok()) << a.error().message;
    ASSERT_EQ(a->size(), 2u);
    EXPECT_EQ((*a)[1], cv::Point3f(-1, -2, -3));

    std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 2\n"
                      "property uchar flag\nproperty float x\nproperty float y\nproperty float z\n"
                      "property list uchar float extra\nend_header\n";
    const auto put = [&](const void* p, size_t n) { bin.append(static_cast<const char*>(p), n); };
    for (int v = 0; v < 2; ++v) {
        const uint8_t flag = 9, count = static_cast<uint8_t>(v + 1);
        const float xyz[3] = {1.0f + v, 2.0f, 3.0f}, extra[2] = {7, 8};
        put(&flag, 1);
        put(xyz, sizeof xyz);
        put(&count, 1);
        put(extra, sizeof(float) * count);
    }
    auto b = parsePly(bin, "b.ply");
    ASSERT_TRUE(b.ok()) << b.error().message;
    ASSERT_EQ(b->size(), 2u);
    EXPECT_EQ((*b)[1], cv::Point3f(2, 2, 3));
}

TEST(PlyFile, RefusesDamagedFiles) {
    const auto expectBad = [](const std::string& bytes, const char* what) {
        auto r = parsePly(bytes, "bad.ply");
        ASSERT_FALSE(r.ok()) << what;
        EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
        EXPECT_EQ(r.error().message.rfind("bad.ply: ", 0), 0u) << r.error().message;
        EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
    };
    expectBad("PLY\n", "not a PLY file");
    expectBad("ply\nformat binary_big_endian 1.0\nend_header\n", "binary_big_endian");
    expectBad("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
              "without scalar x, y and z");
    expectBad("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
              "property float z\nend_header\n1 2 3\n",
              "ends after 1 of 2");
    std::string truncated = formatPly(somePoints());
    truncated.resize(truncated.size() - 5);
    expectBad(truncated, "truncated");
    expectBad("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
              "property float z\n",
              "without end_header");
    expectBad("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
              "property float z\nend_header\n1 two 3\n",
              "bad number 'two'");
    auto missing = readPly(test::scratchDir("ply_missing") / "none.ply");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("none.ply: file not found"), std::string::npos);
}

} // namespace
} // namespace vl::io
