// png_chunks.h - the chunk structure of a PNG file checked before it is decoded.
//
// A PNG cut short (a copy that broke off) or with damaged bytes is refused here with what is
// wrong - which chunk, cut short or failing its CRC - instead of libpng printing its own line on
// stderr while OpenCV returns an empty image. The chunk walk reads no pixel data, so it costs
// one pass of CRC-32 over the file (about 1 ms for a 1280x1024 frame).
#pragma once

#include <string_view>

#include "pipeline/base/expected.h"

namespace vl::io {

// Whether `bytes` begin with the 8-byte PNG signature.
[[nodiscard]] bool hasPngSignature(std::string_view bytes);

// Walks the chunks of a file that has the PNG signature: IHDR first, each chunk inside the file
// with its CRC-32 right, up to IEND (bytes after IEND are allowed). BadInput with a message
// without the file's name (the caller adds it).
Status checkPngChunks(std::string_view bytes);

} // namespace vl::io
