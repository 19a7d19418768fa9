// The PNG chunk walk that runs before libpng: what OpenCV writes passes, and a cut or damaged
// file is refused saying which chunk and why.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "hal/io/png_chunks.h"

namespace vl::io {
namespace {

std::string encodedPng(int depth) {
    cv::Mat image(40, 50, depth == 16 ? CV_16UC1 : CV_8UC1);
    cv::randu(image, 0, depth == 16 ? 4096 : 256);
    std::vector<uint8_t> png;
    EXPECT_TRUE(cv::imencode(".png", image, png));
    return {png.begin(), png.end()};
}

std::string messageOf(const std::string& bytes) {
    const auto s = checkPngChunks(bytes);
    return s ? std::string("ok") : s.error().message;
}

TEST(PngChunks, WhatOpenCvWritesPasses) {
    EXPECT_EQ(messageOf(encodedPng(8)), "ok");
    EXPECT_EQ(messageOf(encodedPng(16)), "ok");
    // Bytes after IEND (some tools append metadata) are not the image's business.
    EXPECT_EQ(messageOf(encodedPng(8) + "trailing"), "ok");
}

TEST(PngChunks, ACutFileIsCutShortAtEveryLength) {
    const std::string png = encodedPng(8);
    for (size_t cut = 8; cut < png.size(); ++cut)
        EXPECT_NE(messageOf(png.substr(0, cut)).find("cut short"), std::string::npos) << cut;
}

TEST(PngChunks, ADamagedByteFailsItsChunksCrc) {
    std::string png = encodedPng(8);
    png[png.size() / 2] = static_cast<char>(png[png.size() / 2] ^ 0x10);
    EXPECT_NE(messageOf(png).find("fails its CRC check"), std::string::npos) << messageOf(png);
}

TEST(PngChunks, TheFirstChunkMustBeIhdrAndTheSignatureThere) {
    std::string png = encodedPng(8);
    png[12] = 'X'; // IHDR -> XHDR
    EXPECT_NE(messageOf(png).find("not IHDR"), std::string::npos) << messageOf(png);
    EXPECT_FALSE(hasPngSignature("GIF89a"));
    EXPECT_NE(messageOf("GIF89a").find("no PNG signature"), std::string::npos);
}

} // namespace
} // namespace vl::io
