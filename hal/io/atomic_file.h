// atomic_file.h - files that are either completely written or not there at all.
//
// Everything veinlight writes (calibration, results, status, frames) goes through here: the
// bytes go to a temporary file beside the target, are flushed, and the temporary is renamed
// over the target, so a crash or a full disk never leaves a half-written file behind.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"

namespace vl::io {

Status writeFileAtomically(const std::filesystem::path& path, std::string_view text);
// Encodes an image as PNG (8 or 16 bit) and writes it atomically.
Status writePngAtomically(const std::filesystem::path& path, const cv::Mat& image);

// A set of output files that appear together or not at all: each is staged as a temporary
// file, and commit() renames them all into place. If anything fails before commit(), or the
// set is destroyed without commit(), the temporaries are removed and no output is written.
class OutputSet {
public:
    explicit OutputSet(std::filesystem::path directory);
    ~OutputSet();
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;

    Status add(const std::string& name, std::string_view bytes);
    Status addPng(const std::string& name, const cv::Mat& image);
    Status commit();

private:
    struct Staged {
        std::filesystem::path temporary;
        std::filesystem::path target;
    };
    std::filesystem::path directory_;
    std::vector<Staged> staged_;
    bool committed_ = false;
};

} // namespace vl::io
