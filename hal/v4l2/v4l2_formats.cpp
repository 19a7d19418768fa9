// v4l2_formats.cpp
#include "hal/v4l2/v4l2_formats.h"

#include <linux/videodev2.h>

namespace vl::hal {

std::string v4l2FourccName(uint32_t fourcc) {
    std::string s;
    for (int i = 0; i < 4; ++i) {
        const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
        s.push_back(c >= 32 && c < 127 ? c : '?');
    }
    while (!s.empty() && s.back() == ' ')
        s.pop_back();
    return s;
}

uint32_t v4l2FourccFromName(const std::string& name) {
    if (name.empty() || name.size() > 4)
        return 0;
    std::string padded = name;
    padded.resize(4, ' ');
    return v4l2_fourcc(padded[0], padded[1], padded[2], padded[3]);
}

std::optional<PixelLayout> v4l2Layout(uint32_t fourcc, int width, int height, uint32_t stride) {
    PixelLayout l;
    l.size = {width, height};
    l.stride = stride;
    l.name = v4l2FourccName(fourcc);
    auto bayer = [&l](PixelEncoding e, BayerOrder o, int bits) {
        l.encoding = e;
        l.bayer = o;
        l.bits = bits;
    };
    switch (fourcc) {
    case V4L2_PIX_FMT_GREY:
        l.encoding = PixelEncoding::Gray8;
        break;
    case V4L2_PIX_FMT_Y10:
        l.encoding = PixelEncoding::Gray16;
        l.bits = 10;
        break;
    case V4L2_PIX_FMT_Y12:
        l.encoding = PixelEncoding::Gray16;
        l.bits = 12;
        break;
    case V4L2_PIX_FMT_Y16:
        l.encoding = PixelEncoding::Gray16;
        l.bits = 16;
        break;
    case V4L2_PIX_FMT_Y10P:
        l.encoding = PixelEncoding::Gray10Packed;
        l.bits = 10;
        break;
    case V4L2_PIX_FMT_YUYV:
    case V4L2_PIX_FMT_YVYU:
        l.encoding = PixelEncoding::Yuyv;
        break;
    case V4L2_PIX_FMT_UYVY:
    case V4L2_PIX_FMT_VYUY:
        l.encoding = PixelEncoding::Uyvy;
        break;
    case V4L2_PIX_FMT_NV12:
    case V4L2_PIX_FMT_NV21:
    case V4L2_PIX_FMT_NV16:
    case V4L2_PIX_FMT_NV61:
    case V4L2_PIX_FMT_NV24:
    case V4L2_PIX_FMT_NV42:
    case V4L2_PIX_FMT_NV12M:
    case V4L2_PIX_FMT_NV21M:
    case V4L2_PIX_FMT_YUV420:
    case V4L2_PIX_FMT_YVU420:
    case V4L2_PIX_FMT_YUV422P:
    case V4L2_PIX_FMT_YUV420M:
    case V4L2_PIX_FMT_YVU420M:
        l.encoding = PixelEncoding::LumaPlane;
        break;
    case V4L2_PIX_FMT_RGB24:
        l.encoding = PixelEncoding::Rgb24;
        break;
    case V4L2_PIX_FMT_BGR24:
        l.encoding = PixelEncoding::Bgr24;
        break;
    case V4L2_PIX_FMT_XBGR32:
    case V4L2_PIX_FMT_ABGR32:
        l.encoding = PixelEncoding::Bgrx32;
        break;
    case V4L2_PIX_FMT_RGBX32:
    case V4L2_PIX_FMT_RGBA32:
        l.encoding = PixelEncoding::Rgbx32;
        break;
    case V4L2_PIX_FMT_SBGGR8:
        bayer(PixelEncoding::Bayer8, BayerOrder::Bggr, 8);
        break;
    case V4L2_PIX_FMT_SGBRG8:
        bayer(PixelEncoding::Bayer8, BayerOrder::Gbrg, 8);
        break;
    case V4L2_PIX_FMT_SGRBG8:
        bayer(PixelEncoding::Bayer8, BayerOrder::Grbg, 8);
        break;
    case V4L2_PIX_FMT_SRGGB8:
        bayer(PixelEncoding::Bayer8, BayerOrder::Rggb, 8);
        break;
    case V4L2_PIX_FMT_SBGGR10:
        bayer(PixelEncoding::Bayer16, BayerOrder::Bggr, 10);
        break;
    case V4L2_PIX_FMT_SGBRG10:
        bayer(PixelEncoding::Bayer16, BayerOrder::Gbrg, 10);
        break;
    case V4L2_PIX_FMT_SGRBG10:
        bayer(PixelEncoding::Bayer16, BayerOrder::Grbg, 10);
        break;
    case V4L2_PIX_FMT_SRGGB10:
        bayer(PixelEncoding::Bayer16, BayerOrder::Rggb, 10);
        break;
    case V4L2_PIX_FMT_SBGGR12:
        bayer(PixelEncoding::Bayer16, BayerOrder::Bggr, 12);
        break;
    case V4L2_PIX_FMT_SGBRG12:
        bayer(PixelEncoding::Bayer16, BayerOrder::Gbrg, 12);
        break;
    case V4L2_PIX_FMT_SGRBG12:
        bayer(PixelEncoding::Bayer16, BayerOrder::Grbg, 12);
        break;
    case V4L2_PIX_FMT_SRGGB12:
        bayer(PixelEncoding::Bayer16, BayerOrder::Rggb, 12);
        break;
    case V4L2_PIX_FMT_SBGGR16:
        bayer(PixelEncoding::Bayer16, BayerOrder::Bggr, 16);
        break;
    case V4L2_PIX_FMT_SGBRG16:
        bayer(PixelEncoding::Bayer16, BayerOrder::Gbrg, 16);
        break;
    case V4L2_PIX_FMT_SGRBG16:
        bayer(PixelEncoding::Bayer16, BayerOrder::Grbg, 16);
        break;
    case V4L2_PIX_FMT_SRGGB16:
        bayer(PixelEncoding::Bayer16, BayerOrder::Rggb, 16);
        break;
    default:
        return std::nullopt;
    }
    if (l.stride == 0)
        l.stride =
            static_cast<uint32_t>(static_cast<double>(width) * bytesPerPixel(l.encoding, l.bits));
    return l;
}

} // namespace vl::hal
