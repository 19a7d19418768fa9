// GrayConverter: every encoding gives the gray image it should, honours row padding, and
// writes into the caller's buffer without reallocating it.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "hal/core/gray_converter.h"

namespace vl::hal {
namespace {

constexpr int kW = 8, kH = 4;

PixelLayout layout(PixelEncoding e, size_t stride, int bits = 8, BayerOrder o = BayerOrder::Rggb) {
    PixelLayout l;
    l.encoding = e;
    l.bits = bits;
    l.bayer = o;
    l.size = {kW, kH};
    l.stride = stride;
    l.name = "test";
    return l;
}

// The expected gray image: a ramp.
uint8_t ramp(int x, int y) {
    return static_cast<uint8_t>(10 + 20 * x + 7 * y);
}

cv::Mat convert(const PixelLayout& l, const std::vector<uint8_t>& data) {
    GrayConverter c;
    EXPECT_TRUE(c.configure(l));
    cv::Mat out(l.size, CV_8UC1, cv::Scalar(0));
    const uint8_t* before = out.data;
    auto s = c.convert(data.data(), data.size(), out);
    EXPECT_TRUE(s) << (s ? "" : s.error().message);
    EXPECT_EQ(out.data, before) << "the caller's buffer is reused";
    return out;
}

void expectRamp(const cv::Mat& out, int tolerance = 0) {
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            ASSERT_NEAR(out.at<uint8_t>(y, x), ramp(x, y), tolerance) << x << "," << y;
}

TEST(GrayConverter, Gray8WithRowPadding) {
    const size_t stride = kW + 8;
    std::vector<uint8_t> d(stride * kH, 0xee);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            d[y * stride + x] = ramp(x, y);
    expectRamp(convert(layout(PixelEncoding::Gray8, stride), d));
}

TEST(GrayConverter, SixteenBitWordsKeepTheHighBits) {
    for (int bits : {10, 12, 16}) {
        const size_t stride = kW * 2;
        std::vector<uint8_t> d(stride * kH);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                const uint16_t v = static_cast<uint16_t>(ramp(x, y) << (bits - 8));
                d[y * stride + 2 * x] = v & 0xff;
                d[y * stride + 2 * x + 1] = v >> 8;
            }
        expectRamp(convert(layout(PixelEncoding::Gray16, stride, bits), d));
    }
}

TEST(GrayConverter, PackedRaw10TakesTheFirstFourBytesOfEachFive) {
    const size_t stride = kW * 5 / 4;
    std::vector<uint8_t> d(stride * kH);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            d[y * stride + (x / 4) * 5 + x % 4] = ramp(x, y);
            d[y * stride + (x / 4) * 5 + 4] = 0xff; // the low bits of the four
        }
    expectRamp(convert(layout(PixelEncoding::Gray10Packed, stride, 10), d));
}

TEST(GrayConverter, LumaOfPackedYuv) {
    std::vector<uint8_t> yuyv(kW * 2 * kH), uyvy(kW * 2 * kH);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            yuyv[y * kW * 2 + 2 * x] = ramp(x, y);
            yuyv[y * kW * 2 + 2 * x + 1] = 128;
            uyvy[y * kW * 2 + 2 * x] = 128;
            uyvy[y * kW * 2 + 2 * x + 1] = ramp(x, y);
        }
    expectRamp(convert(layout(PixelEncoding::Yuyv, kW * 2), yuyv));
    expectRamp(convert(layout(PixelEncoding::Uyvy, kW * 2), uyvy));
}

TEST(GrayConverter, RgbOrdersAreTellApart) {
    // Pure red in memory order R,G,B is dark-ish gray (0.299), pure blue darker (0.114).
    std::vector<uint8_t> rgb(kW * 3 * kH, 0);
    for (size_t i = 0; i < rgb.size(); i += 3)
        rgb[i] = 255; // first byte
    const cv::Mat asRgb = convert(layout(PixelEncoding::Rgb24, kW * 3), rgb);
    const cv::Mat asBgr = convert(layout(PixelEncoding::Bgr24, kW * 3), rgb);
    EXPECT_NEAR(asRgb.at<uint8_t>(0, 0), 76, 1); // red
    EXPECT_NEAR(asBgr.at<uint8_t>(0, 0), 29, 1); // blue
}

TEST(GrayConverter, BayerOfAFlatSceneIsFlat) {
    for (BayerOrder o : {BayerOrder::Bggr, BayerOrder::Gbrg, BayerOrder::Grbg, BayerOrder::Rggb}) {
        std::vector<uint8_t> d(kW * kH, 120);
        const cv::Mat out = convert(layout(PixelEncoding::Bayer8, kW, 8, o), d);
        EXPECT_EQ(cv::countNonZero(out != 120), 0);
        std::vector<uint8_t> d16(kW * 2 * kH);
        for (size_t i = 0; i < d16.size(); i += 2) {
            d16[i] = (120 << 2) & 0xff;
            d16[i + 1] = (120 << 2) >> 8;
        }
        const cv::Mat out16 = convert(layout(PixelEncoding::Bayer16, kW * 2, 10, o), d16);
        EXPECT_EQ(cv::countNonZero(out16 != 120), 0);
    }
}

TEST(GrayConverter, RefusesShortFramesAndBadStrides) {
    GrayConverter c;
    EXPECT_FALSE(c.configure(layout(PixelEncoding::Gray16, kW))) << "stride shorter than a row";
    ASSERT_TRUE(c.configure(layout(PixelEncoding::Gray8, kW)));
    std::vector<uint8_t> d(kW * kH - 1);
    cv::Mat out;
    auto s = c.convert(d.data(), d.size(), out);
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("needs 32"), std::string::npos) << s.error().message;
}

TEST(GrayConverter, MonoIsPreferredOverLumaColourAndMosaic) {
    EXPECT_LT(encodingPreference(PixelEncoding::Gray8), encodingPreference(PixelEncoding::Gray16));
    EXPECT_LT(encodingPreference(PixelEncoding::Gray16),
              encodingPreference(PixelEncoding::LumaPlane));
    EXPECT_LT(encodingPreference(PixelEncoding::LumaPlane),
              encodingPreference(PixelEncoding::Yuyv));
    EXPECT_LT(encodingPreference(PixelEncoding::Yuyv), encodingPreference(PixelEncoding::Rgb24));
    EXPECT_LT(encodingPreference(PixelEncoding::Rgb24), encodingPreference(PixelEncoding::Bayer8));
}

} // namespace
} // namespace vl::hal
