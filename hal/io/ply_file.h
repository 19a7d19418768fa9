// ply_file.h - point clouds as PLY (x y z float32, millimetres), the format of OUT/skin.ply in
// shared/spec/capture-format.md.
//
// The writer emits binary_little_endian (compact, exact) or ASCII; the reader accepts both, with
// any scalar property types and extra properties or elements (their values are skipped), so
// that clouds written by other tools can be read back for comparison.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"

namespace vl::io {

enum class PlyFormat { Ascii, BinaryLittleEndian };

// The bytes of a PLY file holding the points as vertices. `comment` (one line) goes into the
// header.
std::string formatPly(std::span<const cv::Point3f> points,
                      PlyFormat format = PlyFormat::BinaryLittleEndian,
                      std::string_view comment = {});
// Writes atomically (hal/io/atomic_file.h).
Status writePly(const std::filesystem::path& path, std::span<const cv::Point3f> points,
                PlyFormat format = PlyFormat::BinaryLittleEndian, std::string_view comment = {});

// Parses the vertices' x, y, z; `where` names the source in errors.
Expected<std::vector<cv::Point3f>> parsePly(std::string_view bytes, const std::string& where);
Expected<std::vector<cv::Point3f>> readPly(const std::filesystem::path& path);

} // namespace vl::io
