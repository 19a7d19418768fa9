// v4l2_formats.h - the V4L2 pixel formats veinlight can turn into 8-bit gray.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "hal/core/gray_converter.h"

namespace vl::hal {

// "GREY", "Y10 " -> "Y10": the fourcc as text, trailing blanks dropped.
std::string v4l2FourccName(uint32_t fourcc);
// The inverse, for camera.pixel_format ("GREY", "Y16", "YUYV"); 0 if it is not 1 to 4 chars.
uint32_t v4l2FourccFromName(const std::string& name);

// The layout of `fourcc` frames of `width` x `height` with `stride` bytes per row, or nullopt
// for formats veinlight does not convert (compressed, packed Bayer, ...).
std::optional<PixelLayout> v4l2Layout(uint32_t fourcc, int width, int height, uint32_t stride);

} // namespace vl::hal
