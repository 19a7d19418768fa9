// yaml_file.h - opening the OpenCV YAML files the device reads (calib.yaml, patterns.yaml,
// board.yaml, a classifier model) the same way: a missing file, text that is not YAML and a
// document that is not a mapping of named nodes are errors naming the file. A UTF-8 byte order
// mark at the start (a Windows editor's) is skipped; CRLF line ends OpenCV reads as they are.
//
// cv::FileStorage asserts (throws) when a node is looked up by name in a document whose top is
// a list or a plain value, so a reader must not look anything up before this has checked it.
#pragma once

#include <filesystem>

#include <opencv2/core/persistence.hpp>

#include "pipeline/base/expected.h"

namespace vl::io {

// Opens `path` into `fs` for reading; ok when its top level is a mapping with at least one node.
Status openYamlMapping(const std::filesystem::path& path, cv::FileStorage& fs);

} // namespace vl::io
