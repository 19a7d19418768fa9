// png_chunks.cpp - see png_chunks.h.
#include "hal/io/png_chunks.h"

#include <array>
#include <cstdint>
#include <string>

namespace vl::io {
namespace {

constexpr std::string_view kSignature("\x89PNG\r\n\x1a\n", 8);

// CRC-32 of ISO 3309 / PNG (polynomial 0xEDB88320, reflected), table-driven.
constexpr std::array<uint32_t, 256> makeCrcTable() {
    std::array<uint32_t, 256> table{};
    for (uint32_t n = 0; n < 256; ++n) {
        uint32_t c = n;
        for (int k = 0; k < 8; ++k)
            c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1U) : c >> 1U;
        table[n] = c;
    }
    return table;
}

constexpr std::array<uint32_t, 256> kCrcTable = makeCrcTable();

uint32_t crc32(std::string_view bytes) {
    uint32_t c = 0xFFFFFFFFU;
    for (const char ch : bytes)
        c = kCrcTable[(c ^ static_cast<uint8_t>(ch)) & 0xFFU] ^ (c >> 8U);
    return c ^ 0xFFFFFFFFU;
}

uint32_t bigEndian32(std::string_view bytes, size_t at) {
    uint32_t v = 0;
    for (size_t k = 0; k < 4; ++k)
        v = (v << 8U) | static_cast<uint8_t>(bytes[at + k]);
    return v;
}

// A chunk type as text, its bytes escaped where they are not letters (a damaged type).
std::string typeText(std::string_view type) {
    std::string out;
    for (const char c : type) {
        if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z')) {
            out += c;
        } else {
            static constexpr char kHex[] = "0123456789abcdef";
            const auto u = static_cast<uint8_t>(c);
            out += "\\x";
            out += kHex[u >> 4U];
            out += kHex[u & 0xFU];
        }
    }
    return out;
}

} // namespace

bool hasPngSignature(std::string_view bytes) {
    return bytes.substr(0, kSignature.size()) == kSignature;
}

Status checkPngChunks(std::string_view bytes) {
    if (!hasPngSignature(bytes))
        return Error::badInput("not a PNG file (no PNG signature)");
    size_t at = kSignature.size();
    for (int index = 0;; ++index) {
        const std::string which = "chunk " + std::to_string(index);
        if (at + 8 > bytes.size())
            return Error::badInput("cut short: ends before the IEND chunk (" + which +
                                   " has no header)");
        const uint32_t length = bigEndian32(bytes, at);
        const std::string_view type = bytes.substr(at + 4, 4);
        const std::string name = which + " (" + typeText(type) + ")";
        if (index == 0 && type != "IHDR")
            return Error::badInput("the first chunk is " + typeText(type) + ", not IHDR");
        // PNG limits a chunk to 2^31 - 1 bytes; the comparison is in 64 bits.
        if (length > 0x7FFFFFFFU || at + 12 + uint64_t{length} > bytes.size())
            return Error::badInput("cut short: " + name + " of " + std::to_string(length) +
                                   " bytes runs past the end of the file");
        const uint32_t stored = bigEndian32(bytes, at + 8 + length);
        if (crc32(bytes.substr(at + 4, 4 + size_t{length})) != stored)
            return Error::badInput("damaged: " + name + " fails its CRC check");
        at += 12 + size_t{length};
        if (type == "IEND")
            return {};
    }
}

} // namespace vl::io
