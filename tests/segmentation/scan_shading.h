// scan_shading.h - each view's shading map from a simulated capture's own skin scan (gray/),
// as the device computes it once a scan is at hand (structured_light/skin_shading.h), for the
// segmentation's figures "with the skin scan".
#pragma once

#include <array>
#include <filesystem>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"

namespace vl::segmentation::eval {

// Left and right maps; an error naming the capture when it has no gray/ set or its scan fails.
Expected<std::array<cv::Mat1f, 2>> shadingFromScan(const std::filesystem::path& capture);

} // namespace vl::segmentation::eval
