// Capture directories: a valid one opens; each kind of damage is named.
#include <gtest/gtest.h>

#include "hal/io/capture_dir.h"
#include "tests/support/test_support.h"

namespace vl::io {
namespace {

using structured_light::GrayCodeLayout;

CalibFile smallCalib() {
    CalibFile c;
    geometry::CameraModel cam;
    cam.K = {100, 0, 32, 0, 100, 24, 0, 0, 1};
    cam.dist = {0, 0, 0, 0, 0};
    cam.size = {64, 48};
    c.left = cam;
    c.right = cam;
    c.leftToRight = geometry::RigidTransform{cv::Matx33d::eye(), {-50, 0, 0}};
    c.projSize = cv::Size(40, 30);
    return c;
}

std::filesystem::path writeSmallCapture(const std::string& name) {
    const auto dir = test::scratchDir(name);
    CaptureWriter w(dir);
    EXPECT_TRUE(w.writeCalib(smallCalib()).ok());
    const cv::Mat img(48, 64, CV_8UC1, cv::Scalar(100));
    for (int f = 0; f < 2; ++f) {
        EXPECT_TRUE(w.writeNir(View::Left, f, img).ok());
        EXPECT_TRUE(w.writeNir(View::Right, f, img).ok());
    }
    const GrayCodeLayout layout({40, 30}, 1);
    EXPECT_TRUE(w.writePatterns(layout).ok());
    for (View v : {View::Left, View::Right})
        for (int i = 0; i < layout.patternCount(); ++i)
            EXPECT_TRUE(w.writeGray(v, layout.patternAt(i), img).ok());
    return dir;
}

TEST(CaptureDir, ValidCaptureOpensAndLoads) {
    const auto dir = writeSmallCapture("capture_valid");
    auto c = openCapture(dir);
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(c->nirFrames, (std::vector<int>{0, 1}));
    ASSERT_TRUE(c->gray.has_value());
    EXPECT_EQ(c->grayViews.size(), 2u);
    auto nir = loadNir(*c, View::Right, 1);
    ASSERT_TRUE(nir.ok()) << nir.error().message;
    EXPECT_EQ(nir->size(), cv::Size(64, 48));
    auto gray = loadGray(*c, View::Left);
    ASSERT_TRUE(gray.ok()) << gray.error().message;
    EXPECT_EQ(static_cast<int>(gray->size()), c->gray->patternCount());
}

TEST(CaptureDir, MissingPatternImageIsNamed) {
    const auto dir = writeSmallCapture("capture_missing");
    std::filesystem::remove(dir / "gray" / "left_col_02_neg.png");
    auto c = openCapture(dir);
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("left_col_02_neg.png"), std::string::npos)
        << c.error().message;
}

TEST(CaptureDir, LoneNirViewIsNamed) {
    const auto dir = writeSmallCapture("capture_lone");
    std::filesystem::remove(dir / "nir" / "right_0001.png");
    auto c = openCapture(dir);
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("right_0001.png"), std::string::npos) << c.error().message;
}

TEST(CaptureDir, PatternsYamlThatDisagreesIsRejected) {
    const auto dir = writeSmallCapture("capture_badyaml");
    cv::FileStorage fs((dir / "gray" / "patterns.yaml").string(), cv::FileStorage::WRITE);
    fs << "proj_size" << (cv::Mat_<int>(1, 2) << 40, 30);
    fs << "pixels_per_code" << 1 << "col_bits" << 7 << "row_bits" << 5 << "col_shift" << 12
       << "row_shift" << 1;
    fs.release();
    auto c = openCapture(dir);
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("col_bits"), std::string::npos) << c.error().message;
}

TEST(CaptureDir, WrongSizeImageIsNamedAtLoad) {
    const auto dir = writeSmallCapture("capture_size");
    CaptureWriter w(dir);
    ASSERT_TRUE(w.writeNir(View::Left, 0, cv::Mat(40, 64, CV_8UC1, cv::Scalar(1))).ok());
    auto c = openCapture(dir);
    ASSERT_TRUE(c.ok());
    auto img = loadNir(*c, View::Left, 0);
    ASSERT_FALSE(img.ok());
    EXPECT_NE(img.error().message.find("left_0000.png"), std::string::npos);
    EXPECT_NE(img.error().message.find("64x40"), std::string::npos) << img.error().message;
}

TEST(CaptureDir, SixteenBitImagesKeepTheirContrast) {
    cv::Mat tenBit(4, 4, CV_16UC1, cv::Scalar(512));
    tenBit.at<uint16_t>(0, 0) = 1023;
    const cv::Mat g = toGray8(tenBit);
    EXPECT_EQ(g.type(), CV_8UC1);
    EXPECT_EQ(g.at<uint8_t>(1, 1), 128);
    EXPECT_EQ(g.at<uint8_t>(0, 0), 255);
}

} // namespace
} // namespace vl::io
