// The V4L2 and libcamera format tables: which formats convert, and how.
#include <linux/videodev2.h>

#include <gtest/gtest.h>
#include <libcamera/formats.h>

#include "hal/libcamera/libcamera_formats.h"
#include "hal/v4l2/v4l2_formats.h"

namespace vl::hal {
namespace {

TEST(V4l2Formats, FourccNamesRoundTrip) {
    EXPECT_EQ(v4l2FourccName(V4L2_PIX_FMT_GREY), "GREY");
    EXPECT_EQ(v4l2FourccName(V4L2_PIX_FMT_Y10), "Y10");
    EXPECT_EQ(v4l2FourccFromName("Y10"), V4L2_PIX_FMT_Y10);
    EXPECT_EQ(v4l2FourccFromName("YUYV"), V4L2_PIX_FMT_YUYV);
    EXPECT_EQ(v4l2FourccFromName(""), 0u);
    EXPECT_EQ(v4l2FourccFromName("TOOLONG"), 0u);
}

TEST(V4l2Formats, LayoutsOfTheFormatsNirCamerasUse) {
    auto grey = v4l2Layout(V4L2_PIX_FMT_GREY, 640, 480, 0);
    ASSERT_TRUE(grey);
    EXPECT_EQ(grey->encoding, PixelEncoding::Gray8);
    EXPECT_EQ(grey->stride, 640u) << "a stride the driver left 0 is computed";
    auto y10 = v4l2Layout(V4L2_PIX_FMT_Y10, 640, 480, 1280);
    ASSERT_TRUE(y10);
    EXPECT_EQ(y10->encoding, PixelEncoding::Gray16);
    EXPECT_EQ(y10->bits, 10);
    EXPECT_EQ(v4l2Layout(V4L2_PIX_FMT_Y10P, 640, 480, 800)->encoding, PixelEncoding::Gray10Packed);
    EXPECT_EQ(v4l2Layout(V4L2_PIX_FMT_YUYV, 640, 480, 1280)->encoding, PixelEncoding::Yuyv);
    EXPECT_EQ(v4l2Layout(V4L2_PIX_FMT_NV12, 640, 480, 640)->encoding, PixelEncoding::LumaPlane);
    EXPECT_EQ(v4l2Layout(V4L2_PIX_FMT_SBGGR8, 640, 480, 640)->bayer, BayerOrder::Bggr);
    EXPECT_FALSE(v4l2Layout(V4L2_PIX_FMT_MJPEG, 640, 480, 0)) << "compressed: not for us";
}

TEST(LibcameraFormats, MonoRawYuvAndRgbInMemoryOrder) {
    EXPECT_EQ(libcameraLayout(libcamera::formats::R8, 64, 64, 64)->encoding, PixelEncoding::Gray8);
    EXPECT_EQ(libcameraLayout(libcamera::formats::R10, 64, 64, 128)->bits, 10);
    EXPECT_EQ(libcameraLayout(libcamera::formats::R10_CSI2P, 64, 64, 80)->encoding,
              PixelEncoding::Gray10Packed);
    // DRM naming: BGR888 is R, G, B in memory; RGB888 is B, G, R.
    EXPECT_EQ(libcameraLayout(libcamera::formats::BGR888, 64, 64, 192)->encoding,
              PixelEncoding::Rgb24);
    EXPECT_EQ(libcameraLayout(libcamera::formats::RGB888, 64, 64, 192)->encoding,
              PixelEncoding::Bgr24);
    EXPECT_EQ(libcameraLayout(libcamera::formats::NV12, 64, 64, 64)->encoding,
              PixelEncoding::LumaPlane);
    EXPECT_EQ(libcameraLayout(libcamera::formats::SRGGB12, 64, 64, 128)->bayer, BayerOrder::Rggb);
    EXPECT_FALSE(libcameraLayout(libcamera::formats::MJPEG, 64, 64, 0));
}

} // namespace
} // namespace vl::hal
