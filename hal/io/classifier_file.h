// classifier_file.h - a trained vessel classifier (pipeline/segmentation/vessel_classifier.h)
// as an OpenCV YAML file: the format's name, where it was trained, the features it takes (by
// name, in order), the threshold and each layer's weights and biases. Read strictly (every
// node checked, errors name the file and the node) and written atomically.
#pragma once

#include <filesystem>
#include <string>

#include "pipeline/base/expected.h"
#include "pipeline/segmentation/vessel_classifier.h"

namespace vl::io {

// The value of the file's `format` node; a file with another one is refused.
inline constexpr const char* kClassifierFormat = "veinlight vessel classifier 1";

// The model as it is in the file; VesselClassifier::create() then checks it against the
// features this build computes.
Expected<segmentation::VesselClassifierModel>
readClassifierModel(const std::filesystem::path& path);
std::string formatClassifierModel(const segmentation::VesselClassifierModel& model);
Status writeClassifierModel(const std::filesystem::path& path,
                            const segmentation::VesselClassifierModel& model);

} // namespace vl::io
