// calibrate_support.h - what the `veinlight calibrate` subcommands share: the board option,
// file globs, loading an image and finding the board in it, and the per-view report.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/calibration/calibration_types.h"
#include "pipeline/calibration/chessboard.h"
#include "pipeline/calibration/stereo_calibration.h"

namespace vl::cli::calibrate {

// "9x6" (inner corners, columns x rows) and a square size -> a validated board.
Expected<calibration::Chessboard> parseBoard(const std::string& text, double squareMm);

// The files a shell-style pattern matches, sorted; none is an error naming the option.
Expected<std::vector<std::filesystem::path>> expandGlob(std::string_view option,
                                                        const std::string& pattern);

// Keeps every image of one set (one camera's) the same size.
class ImageSet {
public:
    explicit ImageSet(std::string what)
        : what_(std::move(what)) {}
    // Reads the image (any format OpenCV reads, colour converted to grey) and checks its size
    // against the set's first; errors name the file.
    Expected<cv::Mat> load(const std::filesystem::path& path);
    [[nodiscard]] cv::Size size() const { return size_; }

private:
    std::string what_;
    cv::Size size_;
    std::filesystem::path first_;
};

// Finds the board in an image; where it is not found, prints a warning naming the file and
// returns nothing (the view is skipped).
std::optional<calibration::BoardView> findBoard(const cv::Mat& image,
                                                const std::filesystem::path& path,
                                                const calibration::Chessboard& board);

void warn(const std::string& message);

// "0.4079" (4 decimals), or "-" for a view left out.
std::string px(double value);

// The table of stereo views (left, right and pair RMS; notes for views left out) and the
// summary lines of the fitted cameras and pair.
void printStereoReport(const calibration::StereoCalibration& cal,
                       std::span<const calibration::StereoView> views);
void printCamera(const char* name, const geometry::CameraModel& cam, double rmsPx, int views);

// The distortion model in words: "5 distortion coefficients (standard)".
std::string describeModel(const geometry::CameraModel& cam);

// Checks that FILE can be written (its folder exists) before any work is done.
Status checkOutputPath(const std::filesystem::path& out);

} // namespace vl::cli::calibrate
