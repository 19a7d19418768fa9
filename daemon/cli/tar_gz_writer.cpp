// tar_gz_writer.cpp - ustar headers (POSIX.1-1988) through zlib's deflate with a gzip wrapper.
#include "daemon/cli/tar_gz_writer.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <zlib.h>

namespace vl::cli {

namespace {

constexpr size_t kBlock = 512;

// Writes `value` as zero-padded octal into field[0 .. width-2] followed by a NUL.
bool putOctal(char* field, size_t width, uint64_t value) {
    std::string digits;
    do {
        digits.insert(digits.begin(), static_cast<char>('0' + (value & 7U)));
        value >>= 3U;
    } while (value != 0);
    if (digits.size() > width - 1)
        return false;
    std::memset(field, '0', width - 1);
    std::memcpy(field + (width - 1 - digits.size()), digits.data(), digits.size());
    field[width - 1] = '\0';
    return true;
}

} // namespace

struct TarGzWriter::Impl {
    z_stream z{};
    bool open = false;
    bool finished = false;
    std::string out;

    Status deflateBytes(const char* data, size_t size, int flush) {
        if (!open)
            return Error::failed("gzip: stream not open");
        // zlib's avail_in is 32-bit: feed large files in pieces.
        do {
            const size_t piece = std::min<size_t>(size, 1U << 30U);
            z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data));
            z.avail_in = static_cast<uInt>(piece);
            const int pieceFlush = piece == size ? flush : Z_NO_FLUSH;
            int rc = Z_OK;
            do {
                std::array<char, 64 * 1024> buffer{};
                z.next_out = reinterpret_cast<Bytef*>(buffer.data());
                z.avail_out = static_cast<uInt>(buffer.size());
                rc = deflate(&z, pieceFlush);
                if (rc == Z_STREAM_ERROR)
                    return Error::failed("gzip: deflate failed");
                out.append(buffer.data(), buffer.size() - z.avail_out);
            } while (z.avail_out == 0 || (pieceFlush == Z_FINISH && rc != Z_STREAM_END));
            data += piece;
            size -= piece;
        } while (size > 0);
        return {};
    }
};

TarGzWriter::TarGzWriter()
    : impl_(std::make_unique<Impl>()) {
    // windowBits 15 + 16: a gzip header and trailer instead of a raw zlib stream.
    if (deflateInit2(&impl_->z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8,
                     Z_DEFAULT_STRATEGY) == Z_OK)
        impl_->open = true;
}

TarGzWriter::~TarGzWriter() {
    if (impl_->open)
        deflateEnd(&impl_->z);
}

Status TarGzWriter::add(const std::string& name, std::string_view bytes, int64_t mtime,
                        unsigned mode) {
    if (impl_->finished)
        return Error::failed(name + ": archive already finished");
    if (name.empty() || name.front() == '/')
        return Error::failed("\"" + name + "\": archive names must be relative");
    // Split into ustar's prefix (folders) and name at a '/' that makes both parts fit.
    std::string prefix;
    std::string base = name;
    if (name.size() > 100) {
        size_t cut = name.rfind('/', 155);
        while (cut != std::string::npos && name.size() - cut - 1 > 100)
            cut = cut == 0 ? std::string::npos : name.rfind('/', cut - 1);
        if (cut == std::string::npos || cut > 155)
            return Error::failed(name + ": path too long for a tar archive");
        prefix = name.substr(0, cut);
        base = name.substr(cut + 1);
    }
    std::array<char, kBlock> h{};
    std::memcpy(h.data(), base.data(), base.size());
    bool fits = putOctal(&h[100], 8, mode & 07777U);
    fits = fits && putOctal(&h[108], 8, 0) && putOctal(&h[116], 8, 0);
    fits = fits && putOctal(&h[124], 12, bytes.size());
    fits = fits && putOctal(&h[136], 12, mtime > 0 ? static_cast<uint64_t>(mtime) : 0);
    if (!fits)
        return Error::failed(name + ": too large for a tar archive");
    h[156] = '0'; // regular file
    std::memcpy(&h[257], "ustar", 6);
    std::memcpy(&h[263], "00", 2);
    std::memcpy(&h[265], "root", 4);
    std::memcpy(&h[297], "root", 4);
    std::memcpy(&h[345], prefix.data(), prefix.size());
    // The checksum is computed with its own field read as eight spaces.
    std::memset(&h[148], ' ', 8);
    unsigned sum = 0;
    for (const char c : h)
        sum += static_cast<unsigned char>(c);
    putOctal(&h[148], 7, sum);
    h[155] = ' ';

    if (auto s = impl_->deflateBytes(h.data(), h.size(), Z_NO_FLUSH); !s)
        return s;
    if (!bytes.empty())
        if (auto s = impl_->deflateBytes(bytes.data(), bytes.size(), Z_NO_FLUSH); !s)
            return s;
    const size_t pad = (kBlock - bytes.size() % kBlock) % kBlock;
    if (pad > 0) {
        const std::array<char, kBlock> zeros{};
        if (auto s = impl_->deflateBytes(zeros.data(), pad, Z_NO_FLUSH); !s)
            return s;
    }
    return {};
}

Expected<std::string> TarGzWriter::finish() {
    if (impl_->finished)
        return Error::failed("archive already finished");
    impl_->finished = true;
    // End of archive: two zero blocks.
    const std::array<char, 2 * kBlock> zeros{};
    if (auto s = impl_->deflateBytes(zeros.data(), zeros.size(), Z_FINISH); !s)
        return s.error();
    return std::move(impl_->out);
}

} // namespace vl::cli
