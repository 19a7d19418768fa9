// libcamera_formats.cpp
#include "hal/libcamera/libcamera_formats.h"

#include <libcamera/formats.h>

namespace vl::hal {

namespace lf = libcamera::formats;

std::optional<PixelLayout> libcameraLayout(const libcamera::PixelFormat& f, int width, int height,
                                           unsigned stride) {
    PixelLayout l;
    l.size = {width, height};
    l.stride = stride;
    l.name = f.toString();
    auto set = [&l](PixelEncoding e, int bits = 8, BayerOrder o = BayerOrder::Rggb) {
        l.encoding = e;
        l.bits = bits;
        l.bayer = o;
    };
    using E = PixelEncoding;
    using B = BayerOrder;
    // libcamera names packed RGB by the DRM convention (the letters read from the most
    // significant byte): BGR888 is R, G, B in memory, XRGB8888 is B, G, R, X.
    if (f == lf::R8)
        set(E::Gray8);
    else if (f == lf::R10)
        set(E::Gray16, 10);
    else if (f == lf::R12)
        set(E::Gray16, 12);
    else if (f == lf::R10_CSI2P)
        set(E::Gray10Packed, 10);
    else if (f == lf::YUYV || f == lf::YVYU)
        set(E::Yuyv);
    else if (f == lf::UYVY || f == lf::VYUY)
        set(E::Uyvy);
    else if (f == lf::NV12 || f == lf::NV21 || f == lf::NV16 || f == lf::NV61 || f == lf::NV24 ||
             f == lf::NV42 || f == lf::YUV420 || f == lf::YVU420 || f == lf::YUV422 ||
             f == lf::YVU422 || f == lf::YUV444 || f == lf::YVU444)
        set(E::LumaPlane);
    else if (f == lf::BGR888)
        set(E::Rgb24);
    else if (f == lf::RGB888)
        set(E::Bgr24);
    else if (f == lf::XRGB8888 || f == lf::ARGB8888)
        set(E::Bgrx32);
    else if (f == lf::XBGR8888 || f == lf::ABGR8888)
        set(E::Rgbx32);
    else if (f == lf::SBGGR8)
        set(E::Bayer8, 8, B::Bggr);
    else if (f == lf::SGBRG8)
        set(E::Bayer8, 8, B::Gbrg);
    else if (f == lf::SGRBG8)
        set(E::Bayer8, 8, B::Grbg);
    else if (f == lf::SRGGB8)
        set(E::Bayer8, 8, B::Rggb);
    else if (f == lf::SBGGR10)
        set(E::Bayer16, 10, B::Bggr);
    else if (f == lf::SGBRG10)
        set(E::Bayer16, 10, B::Gbrg);
    else if (f == lf::SGRBG10)
        set(E::Bayer16, 10, B::Grbg);
    else if (f == lf::SRGGB10)
        set(E::Bayer16, 10, B::Rggb);
    else if (f == lf::SBGGR12)
        set(E::Bayer16, 12, B::Bggr);
    else if (f == lf::SGBRG12)
        set(E::Bayer16, 12, B::Gbrg);
    else if (f == lf::SGRBG12)
        set(E::Bayer16, 12, B::Grbg);
    else if (f == lf::SRGGB12)
        set(E::Bayer16, 12, B::Rggb);
    else if (f == lf::SBGGR16)
        set(E::Bayer16, 16, B::Bggr);
    else if (f == lf::SGBRG16)
        set(E::Bayer16, 16, B::Gbrg);
    else if (f == lf::SGRBG16)
        set(E::Bayer16, 16, B::Grbg);
    else if (f == lf::SRGGB16)
        set(E::Bayer16, 16, B::Rggb);
    else
        return std::nullopt;
    if (l.stride == 0)
        l.stride =
            static_cast<size_t>(static_cast<double>(width) * bytesPerPixel(l.encoding, l.bits));
    return l;
}

} // namespace vl::hal
