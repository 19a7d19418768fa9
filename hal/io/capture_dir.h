// capture_dir.h - the capture directory of shared/spec/capture-format.md: reading it strictly,
// writing it exactly.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hal/io/calib_file.h"
#include "pipeline/base/expected.h"
#include "pipeline/structured_light/gray_code_pattern.h"

namespace vl::io {

enum class View { Left, Right };
[[nodiscard]] inline const char* viewName(View v) {
    return v == View::Left ? "left" : "right";
}

// gray/patterns.yaml: reads and checks every node against the spec's formulas.
Expected<structured_light::GrayCodeLayout> readPatternsFile(const std::filesystem::path& path);
std::string formatPatternsYaml(const structured_light::GrayCodeLayout& layout);
// The views whose whole set of the layout's pattern images is in the gray/ folder `dir`. A file
// other than patterns.yaml and those images, a view with only part of its set, or (with
// leftRequired) no left set is an error naming the file.
Expected<std::vector<View>> grayCodeViews(const std::filesystem::path& dir,
                                          const structured_light::GrayCodeLayout& layout,
                                          bool leftRequired);

// Reads a single-channel 8- or 16-bit PNG; errors name the file. A colour PNG is an error
// unless allowColour, in which case it is returned as read (3 channels, BGR).
Expected<cv::Mat> readImage(const std::filesystem::path& path, bool allowColour = false);
// As readImage, and the image must have this size.
Expected<cv::Mat> readImage(const std::filesystem::path& path, cv::Size expected);
// 16-bit images are scaled to 8 bits by their container's used depth (the next power of two
// above the maximum, so 10- and 12-bit data keep their contrast); 8-bit images are returned.
cv::Mat toGray8(const cv::Mat& image);

// What a capture directory holds, checked but not yet loaded.
struct Capture {
    std::filesystem::path root;
    CalibFile calib;
    std::vector<int> nirFrames;                           // indices present in both views
    std::optional<structured_light::GrayCodeLayout> gray; // when gray/ is present
    std::vector<View> grayViews;                          // views with a complete gray set

    [[nodiscard]] std::filesystem::path nirPath(View v, int frame) const;
    [[nodiscard]] std::filesystem::path grayPath(View v,
                                                 const structured_light::PatternId& id) const;
    [[nodiscard]] bool hasGrayView(View v) const;
};

// Opens and validates a capture: calib.yaml parsed, nir/ frames paired, the gray/ set complete
// for each view present and consistent with patterns.yaml, no unknown files in nir/ or gray/.
// The sizes of images are checked when they are loaded (loadNir / loadGray).
Expected<Capture> openCapture(const std::filesystem::path& root);

// Loads one NIR frame of one view as 8-bit, checked against calib.yaml's size for that view.
Expected<cv::Mat> loadNir(const Capture& capture, View view, int frame);
// Loads the whole Gray-code sequence of one view (layout order: white, black, col..., row...).
Expected<std::vector<cv::Mat>> loadGray(const Capture& capture, View view);

// Writes a capture directory: each file atomically; directories created as needed.
class CaptureWriter {
public:
    explicit CaptureWriter(std::filesystem::path root);
    Status writeCalib(const CalibFile& calib);
    Status writeNir(View view, int frame, const cv::Mat& image);
    Status writePatterns(const structured_light::GrayCodeLayout& layout);
    Status writeGray(View view, const structured_light::PatternId& id, const cv::Mat& image);
    [[nodiscard]] const std::filesystem::path& root() const { return root_; }

private:
    Status ensureDir(const std::filesystem::path& dir);
    std::filesystem::path root_;
};

} // namespace vl::io
