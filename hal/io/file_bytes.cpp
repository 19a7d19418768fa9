// file_bytes.cpp - see file_bytes.h.
#include "hal/io/file_bytes.h"

#include <fstream>

namespace vl::io {

Expected<std::string> readFileBytes(const std::filesystem::path& path, uintmax_t maxBytes) {
    const std::string file = path.string();
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        return Error::badInput(file + ": is a directory, not a file");
    if (!std::filesystem::is_regular_file(path, ec))
        return Error::badInput(file + ": file not found");
    const uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec)
        return Error::badInput(file + ": cannot be read: " + ec.message());
    if (size > maxBytes)
        return Error::badInput(file + ": " + std::to_string(size >> 20U) +
                               " MiB, larger than the " + std::to_string(maxBytes >> 20U) +
                               " MiB such a file may have");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return Error::badInput(file + ": cannot be opened");
    std::string bytes(static_cast<size_t>(size), '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    // A file that shrank since file_size() reads short; one that grew is read as it was then.
    if (in.bad() || static_cast<uintmax_t>(in.gcount()) != size)
        return Error::badInput(file + ": read error (" + std::to_string(in.gcount()) + " of " +
                               std::to_string(size) + " bytes)");
    return bytes;
}

std::string_view withoutByteOrderMark(std::string_view text) {
    constexpr std::string_view kMark("\xEF\xBB\xBF", 3);
    return text.starts_with(kMark) ? text.substr(kMark.size()) : text;
}

} // namespace vl::io
