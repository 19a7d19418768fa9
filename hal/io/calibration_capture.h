// calibration_capture.h - the calibration capture of shared/spec/capture-format.md, read
// strictly: CALIB/calib.yaml (at least left_size, right_size, proj_size; may hold camera
// nodes), CALIB/board.yaml (cols, rows, square_mm), CALIB/pose_NN/{left.png, right.png, gray/}.
// Errors name the file and the problem. Entries of CALIB that are not pose folders (the
// simulator's gt/, notes) are not the reader's business and are ignored, as openCapture does;
// anything unexpected inside a pose folder, or a folder named like a pose but not pose_NN, is
// an error. The simulator writes these captures (hal/sim/capture_renderer.h).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hal/io/calib_file.h"
#include "hal/io/capture_dir.h"
#include "pipeline/base/expected.h"
#include "pipeline/calibration/chessboard.h"
#include "pipeline/structured_light/gray_code_pattern.h"

namespace vl::io {

struct CalibrationPose {
    int index = 0;                         // NN of pose_NN
    std::filesystem::path dir;             // CALIB/pose_NN
    structured_light::GrayCodeLayout gray; // pose_NN/gray/patterns.yaml
    std::vector<View> grayViews;           // views with a complete Gray-code set (left always)

    [[nodiscard]] std::string name() const { return dir.filename().string(); }
    [[nodiscard]] std::filesystem::path imagePath(View v) const {
        return dir / (std::string(viewName(v)) + ".png");
    }
    [[nodiscard]] bool hasGrayView(View v) const;
};

struct CalibrationCapture {
    std::filesystem::path root;
    CalibFile calib;
    calibration::Chessboard board;
    std::vector<CalibrationPose> poses; // by index

    [[nodiscard]] cv::Size leftSize() const;
    [[nodiscard]] cv::Size rightSize() const;
    [[nodiscard]] cv::Size projectorSize() const;
};

// board.yaml: cols and rows (inner corners, integers), square_mm (millimetres, > 0).
Expected<calibration::Chessboard> readBoardFile(const std::filesystem::path& path);
std::string formatBoardYaml(const calibration::Chessboard& board);

// Opens and validates the capture (files listed and checked, images not yet loaded).
Expected<CalibrationCapture> openCalibrationCapture(const std::filesystem::path& root);

// A pose's board image under white light, 8-bit, checked against calib.yaml's size.
Expected<cv::Mat> loadPoseImage(const CalibrationCapture& capture, const CalibrationPose& pose,
                                View view);
// A pose's Gray-code sequence for one view (GrayCodeLayout::patternAt order), 8-bit.
Expected<std::vector<cv::Mat>> loadPoseGray(const CalibrationCapture& capture,
                                            const CalibrationPose& pose, View view);

} // namespace vl::io
