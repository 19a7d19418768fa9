// file_bytes.h - the whole of a file the device was given, read once, for the readers that parse
// from memory (YAML, PNG, PLY, JSON).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "pipeline/base/expected.h"

namespace vl::io {

// The file's bytes. A directory, a path that is no regular file ("file not found"), a file larger
// than `maxBytes` (refused before it is read: a wrong path must not fill the memory), and a file
// that cannot be opened or read are BadInput errors naming the file.
Expected<std::string> readFileBytes(const std::filesystem::path& path, uintmax_t maxBytes);

// `text` without the UTF-8 byte order mark some Windows editors put first (no parser here
// expects one).
std::string_view withoutByteOrderMark(std::string_view text);

} // namespace vl::io
