// tar_gz_writer.h - builds a gzip-compressed ustar archive in memory, for the support bundle.
//
// In memory because the bundle is then written with io::writeFileAtomically (temporary +
// rename): an interrupted `veinlight support-bundle` leaves no truncated archive behind for
// the engineer to pull. The bundle is logs and a few frames, compressed: tens of MB at most.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "pipeline/base/expected.h"

namespace vl::cli {

class TarGzWriter {
public:
    TarGzWriter();
    ~TarGzWriter();
    TarGzWriter(const TarGzWriter&) = delete;
    TarGzWriter& operator=(const TarGzWriter&) = delete;

    // Adds a regular file. `name` is its path inside the archive (relative, '/'-separated);
    // ustar limits it to a 155-character folder part plus a 100-character file part.
    Status add(const std::string& name, std::string_view bytes, int64_t mtime,
               unsigned mode = 0644);
    // Ends the archive and returns the .tar.gz bytes; nothing can be added afterwards.
    Expected<std::string> finish();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace vl::cli
