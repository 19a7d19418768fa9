// libcamera_formats.h - the libcamera pixel formats veinlight can turn into 8-bit gray.
#pragma once

#include <optional>

#include <libcamera/pixel_format.h>

#include "hal/core/gray_converter.h"

namespace vl::hal {

// The layout of the first plane of `format` frames, or nullopt if it cannot be converted.
std::optional<PixelLayout> libcameraLayout(const libcamera::PixelFormat& format, int width,
                                           int height, unsigned stride);

} // namespace vl::hal
