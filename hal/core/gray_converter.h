// gray_converter.h - whatever a camera delivers, as the 8-bit gray image the pipeline wants.
//
// The NIR cameras should be mono sensors (GREY, Y10, Y16, libcamera's R8/R10), but boards
// come with what they have: YUV sensors and ISPs (luma is the gray image), colour sensors
// behind an ISP (RGB), raw colour sensors (Bayer). Each backend maps its own pixel format
// codes to a PixelLayout; this class converts one frame of that layout into a preallocated
// CV_8UC1 image, honouring the row stride, without allocating per frame (configure() makes
// the one scratch buffer the multi-step conversions need).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"

namespace vl::hal {

enum class PixelEncoding {
    Gray8,        // one byte per pixel
    Gray16,       // little-endian 16-bit words, `bits` significant low bits (Y10, Y16, R10)
    Gray10Packed, // MIPI CSI-2 RAW10: 4 pixels in 5 bytes, the first 4 hold the 8 high bits
    Gray12Packed, // MIPI CSI-2 RAW12: 2 pixels in 3 bytes
    LumaPlane,    // planar or semi-planar YUV (NV12, YUV420, ...): the first plane is luma
    Yuyv,         // packed 4:2:2, luma on even bytes
    Uyvy,         // packed 4:2:2, luma on odd bytes
    Rgb24,        // bytes R, G, B
    Bgr24,        // bytes B, G, R
    Bgrx32,       // bytes B, G, R, X
    Rgbx32,       // bytes R, G, B, X
    Bayer8,       // raw colour mosaic, one byte per pixel
    Bayer16,      // raw colour mosaic in 16-bit words, `bits` significant
};

// The first two pixels of the first row of a Bayer mosaic.
enum class BayerOrder { Bggr, Gbrg, Grbg, Rggb };

struct PixelLayout {
    PixelEncoding encoding = PixelEncoding::Gray8;
    int bits = 8; // significant bits per sample
    BayerOrder bayer = BayerOrder::Rggb;
    cv::Size size;
    size_t stride = 0; // bytes per row of the first plane
    std::string name;  // the backend's name of the format, for messages ("GREY", "R10")
};

// Lower is better for a NIR camera: mono first (no conversion), then luma, colour, raw colour.
int encodingPreference(PixelEncoding e);
// Bytes per pixel of the first plane, for strides the driver does not report.
double bytesPerPixel(PixelEncoding e, int bits);

class GrayConverter {
public:
    // Checks the layout and preallocates what convert() needs.
    Status configure(const PixelLayout& layout);
    [[nodiscard]] const PixelLayout& layout() const { return layout_; }

    // `data` holds `bytes` bytes of one frame in the configured layout; `out` is CV_8UC1 at the
    // layout's size (it is created if not, which allocates only the first time).
    Status convert(const uint8_t* data, size_t bytes, cv::Mat& out);

private:
    PixelLayout layout_;
    size_t minBytes_ = 0;
    cv::Mat scratch_; // 8-bit mosaic for Bayer16
};

} // namespace vl::hal
