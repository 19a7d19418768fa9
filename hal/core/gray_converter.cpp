// gray_converter.cpp
#include "hal/core/gray_converter.h"

#include <opencv2/imgproc.hpp>

namespace vl::hal {

namespace {

// OpenCV names a mosaic by the second row's second and third pixels, V4L2 and libcamera by
// the first row's first two: BGGR starts its second row G R, so it is OpenCV's "RG".
int bayerToGrayCode(BayerOrder order) {
    switch (order) {
    case BayerOrder::Bggr:
        return cv::COLOR_BayerRG2GRAY;
    case BayerOrder::Gbrg:
        return cv::COLOR_BayerGR2GRAY;
    case BayerOrder::Grbg:
        return cv::COLOR_BayerGB2GRAY;
    case BayerOrder::Rggb:
        return cv::COLOR_BayerBG2GRAY;
    }
    return cv::COLOR_BayerBG2GRAY;
}

size_t rowBytes(const PixelLayout& l) {
    const auto w = static_cast<size_t>(l.size.width);
    switch (l.encoding) {
    case PixelEncoding::Gray10Packed:
        return (w * 5 + 3) / 4;
    case PixelEncoding::Gray12Packed:
        return (w * 3 + 1) / 2;
    default:
        return static_cast<size_t>(static_cast<double>(w) * bytesPerPixel(l.encoding, l.bits));
    }
}

} // namespace

int encodingPreference(PixelEncoding e) {
    switch (e) {
    case PixelEncoding::Gray8:
        return 0;
    case PixelEncoding::Gray16:
        return 1;
    case PixelEncoding::Gray10Packed:
    case PixelEncoding::Gray12Packed:
        return 2;
    case PixelEncoding::LumaPlane:
        return 3;
    case PixelEncoding::Yuyv:
    case PixelEncoding::Uyvy:
        return 4;
    case PixelEncoding::Rgb24:
    case PixelEncoding::Bgr24:
    case PixelEncoding::Bgrx32:
    case PixelEncoding::Rgbx32:
        return 5;
    case PixelEncoding::Bayer8:
        return 6;
    case PixelEncoding::Bayer16:
        return 7;
    }
    return 100;
}

double bytesPerPixel(PixelEncoding e, int bits) {
    switch (e) {
    case PixelEncoding::Gray8:
    case PixelEncoding::LumaPlane:
    case PixelEncoding::Bayer8:
        return 1.0;
    case PixelEncoding::Gray16:
    case PixelEncoding::Bayer16:
    case PixelEncoding::Yuyv:
    case PixelEncoding::Uyvy:
        return 2.0;
    case PixelEncoding::Gray10Packed:
        return 1.25;
    case PixelEncoding::Gray12Packed:
        return 1.5;
    case PixelEncoding::Rgb24:
    case PixelEncoding::Bgr24:
        return 3.0;
    case PixelEncoding::Bgrx32:
    case PixelEncoding::Rgbx32:
        return 4.0;
    }
    (void)bits;
    return 1.0;
}

Status GrayConverter::configure(const PixelLayout& layout) {
    if (layout.size.width <= 0 || layout.size.height <= 0)
        return Error::failed("format " + layout.name + ": empty frame size");
    const bool sixteen =
        layout.encoding == PixelEncoding::Gray16 || layout.encoding == PixelEncoding::Bayer16;
    if (sixteen && (layout.bits < 8 || layout.bits > 16))
        return Error::failed("format " + layout.name + ": " + std::to_string(layout.bits) +
                             " significant bits in 16-bit words");
    const size_t row = rowBytes(layout);
    if (layout.stride < row)
        return Error::failed("format " + layout.name + ": row stride " +
                             std::to_string(layout.stride) + " is shorter than a row (" +
                             std::to_string(row) + " bytes)");
    if (sixteen && layout.stride % 2 != 0)
        return Error::failed("format " + layout.name + ": odd stride for 16-bit samples");
    layout_ = layout;
    minBytes_ = layout.stride * static_cast<size_t>(layout.size.height - 1) + row;
    if (layout.encoding == PixelEncoding::Bayer16)
        scratch_.create(layout.size, CV_8UC1);
    else
        scratch_.release();
    return {};
}

Status GrayConverter::convert(const uint8_t* data, size_t bytes, cv::Mat& out) {
    if (bytes < minBytes_)
        return Error::failed("format " + layout_.name + ": frame of " + std::to_string(bytes) +
                             " bytes, a " + std::to_string(layout_.size.width) + "x" +
                             std::to_string(layout_.size.height) + " frame needs " +
                             std::to_string(minBytes_));
    out.create(layout_.size, CV_8UC1);
    const int h = layout_.size.height;
    const int w = layout_.size.width;
    // Headers over the driver's memory: no copy, no allocation (cv::Mat does not own it).
    auto* p = const_cast<uint8_t*>(data);
    const size_t step = layout_.stride;
    const double scale16 = 1.0 / static_cast<double>(1 << (layout_.bits - 8));
    switch (layout_.encoding) {
    case PixelEncoding::Gray8:
    case PixelEncoding::LumaPlane:
        cv::Mat(h, w, CV_8UC1, p, step).copyTo(out);
        break;
    case PixelEncoding::Gray16:
        cv::Mat(h, w, CV_16UC1, p, step).convertTo(out, CV_8U, scale16);
        break;
    case PixelEncoding::Gray10Packed:
        for (int y = 0; y < h; ++y) {
            const uint8_t* src = data + step * static_cast<size_t>(y);
            uint8_t* dst = out.ptr<uint8_t>(y);
            for (int x = 0; x < w; ++x)
                dst[x] = src[(x >> 2) * 5 + (x & 3)];
        }
        break;
    case PixelEncoding::Gray12Packed:
        for (int y = 0; y < h; ++y) {
            const uint8_t* src = data + step * static_cast<size_t>(y);
            uint8_t* dst = out.ptr<uint8_t>(y);
            for (int x = 0; x < w; ++x)
                dst[x] = src[(x >> 1) * 3 + (x & 1)];
        }
        break;
    case PixelEncoding::Yuyv:
        cv::extractChannel(cv::Mat(h, w, CV_8UC2, p, step), out, 0);
        break;
    case PixelEncoding::Uyvy:
        cv::extractChannel(cv::Mat(h, w, CV_8UC2, p, step), out, 1);
        break;
    case PixelEncoding::Rgb24:
        cv::cvtColor(cv::Mat(h, w, CV_8UC3, p, step), out, cv::COLOR_RGB2GRAY);
        break;
    case PixelEncoding::Bgr24:
        cv::cvtColor(cv::Mat(h, w, CV_8UC3, p, step), out, cv::COLOR_BGR2GRAY);
        break;
    case PixelEncoding::Bgrx32:
        cv::cvtColor(cv::Mat(h, w, CV_8UC4, p, step), out, cv::COLOR_BGRA2GRAY);
        break;
    case PixelEncoding::Rgbx32:
        cv::cvtColor(cv::Mat(h, w, CV_8UC4, p, step), out, cv::COLOR_RGBA2GRAY);
        break;
    case PixelEncoding::Bayer8:
        cv::cvtColor(cv::Mat(h, w, CV_8UC1, p, step), out, bayerToGrayCode(layout_.bayer));
        break;
    case PixelEncoding::Bayer16:
        cv::Mat(h, w, CV_16UC1, p, step).convertTo(scratch_, CV_8U, scale16);
        cv::cvtColor(scratch_, out, bayerToGrayCode(layout_.bayer));
        break;
    }
    return {};
}

} // namespace vl::hal
