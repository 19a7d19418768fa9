// calibration_capture.cpp
#include "hal/io/calibration_capture.h"

#include <algorithm>
#include <cmath>

#include "hal/io/yaml_file.h"

namespace vl::io {

namespace fs = std::filesystem;
using structured_light::GrayCodeLayout;

namespace {

std::string sizeText(cv::Size s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// "pose_NN" with exactly two digits -> NN.
std::optional<int> poseIndex(const std::string& name) {
    if (name.size() != 7 || name.rfind("pose_", 0) != 0 || !std::isdigit(name[5]) ||
        !std::isdigit(name[6]))
        return std::nullopt;
    return (name[5] - '0') * 10 + (name[6] - '0');
}

Status scanPoseGray(const CalibrationCapture& c, CalibrationPose& pose) {
    const fs::path dir = pose.dir / "gray";
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        return Error::badInput(dir.string() + ": missing (each pose needs its Gray-code "
                                              "sequence)");
    auto layout = readPatternsFile(dir / "patterns.yaml");
    if (!layout)
        return layout.error();
    if (layout->projectorSize() != c.projectorSize())
        return Error::badInput((dir / "patterns.yaml").string() + ": proj_size " +
                               sizeText(layout->projectorSize()) + " disagrees with calib.yaml (" +
                               sizeText(c.projectorSize()) + ")");
    auto views = grayCodeViews(dir, *layout, true);
    if (!views)
        return views.error();
    pose.grayViews = std::move(*views);
    pose.gray = *layout;
    return {};
}

Status scanPose(const CalibrationCapture& c, CalibrationPose& pose) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(pose.dir, ec)) {
        const std::string name = entry.path().filename().string();
        if (name != "left.png" && name != "right.png" && name != "gray")
            return Error::badInput(entry.path().string() +
                                   ": unexpected entry in a pose folder (expected left.png, "
                                   "right.png and gray/)");
    }
    if (ec)
        return Error::badInput(pose.dir.string() + ": cannot list: " + ec.message());
    for (View v : {View::Left, View::Right})
        if (!fs::is_regular_file(pose.imagePath(v), ec))
            return Error::badInput(pose.imagePath(v).string() +
                                   ": missing (the board under white light)");
    return scanPoseGray(c, pose);
}

Expected<int> intNode(const cv::FileStorage& fs, const std::string& file, const char* name) {
    const cv::FileNode n = fs[name];
    if (n.empty())
        return Error::badInput(file + ": missing node '" + name + "'");
    if (!n.isInt())
        return Error::badInput(file + ": node '" + name + "' must be an integer");
    return static_cast<int>(n);
}

} // namespace

bool CalibrationPose::hasGrayView(View v) const {
    return std::find(grayViews.begin(), grayViews.end(), v) != grayViews.end();
}

cv::Size CalibrationCapture::leftSize() const {
    return calib.left ? calib.left->size : calib.leftSize.value_or(cv::Size());
}
cv::Size CalibrationCapture::rightSize() const {
    return calib.right ? calib.right->size : calib.rightSize.value_or(cv::Size());
}
cv::Size CalibrationCapture::projectorSize() const {
    return calib.projector ? calib.projector->size : calib.projSize.value_or(cv::Size());
}

Expected<calibration::Chessboard> readBoardFile(const fs::path& path) {
    const std::string file = path.string();
    cv::FileStorage fs;
    if (auto s = openYamlMapping(path, fs); !s)
        return s.error();
    calibration::Chessboard board;
    auto cols = intNode(fs, file, "cols");
    if (!cols)
        return cols.error();
    auto rows = intNode(fs, file, "rows");
    if (!rows)
        return rows.error();
    const cv::FileNode sq = fs["square_mm"];
    if (sq.empty())
        return Error::badInput(file + ": missing node 'square_mm'");
    if (!sq.isReal() && !sq.isInt())
        return Error::badInput(file + ": node 'square_mm' must be a number");
    board.cols = *cols;
    board.rows = *rows;
    board.squareMm = static_cast<double>(sq);
    if (auto s = board.validate(); !s)
        return s.error().in(file);
    return board;
}

std::string formatBoardYaml(const calibration::Chessboard& board) {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY |
                                    cv::FileStorage::FORMAT_YAML);
    fs << "cols" << board.cols << "rows" << board.rows << "square_mm" << board.squareMm;
    return fs.releaseAndGetString();
}

Expected<CalibrationCapture> openCalibrationCapture(const fs::path& root) {
    std::error_code ec;
    if (!fs::is_directory(root, ec))
        return Error::badInput(root.string() + ": not a directory");
    CalibrationCapture c;
    c.root = root;
    const fs::path calibPath = root / "calib.yaml";
    auto calib = readCalibFile(calibPath);
    if (!calib)
        return calib.error();
    c.calib = *calib;
    for (auto [name, size] :
         {std::pair{"left_size", c.leftSize()}, std::pair{"right_size", c.rightSize()},
          std::pair{"proj_size", c.projectorSize()}})
        if (size.empty())
            return Error::badInput(calibPath.string() + ": missing '" + name +
                                   "' (a calibration capture's calib.yaml needs left_size, "
                                   "right_size and proj_size)");
    auto board = readBoardFile(root / "board.yaml");
    if (!board)
        return board.error();
    c.board = *board;
    for (const auto& entry : fs::directory_iterator(root, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind("pose", 0) != 0)
            continue; // calib.yaml, board.yaml, and what is not the reader's business (gt/)
        const auto index = poseIndex(name);
        if (!index || !entry.is_directory())
            return Error::badInput(entry.path().string() +
                                   ": unexpected entry (pose folders are named pose_NN, two "
                                   "digits)");
        CalibrationPose pose;
        pose.index = *index;
        pose.dir = entry.path();
        c.poses.push_back(std::move(pose));
    }
    if (ec)
        return Error::badInput(root.string() + ": cannot list: " + ec.message());
    std::sort(c.poses.begin(), c.poses.end(),
              [](const CalibrationPose& a, const CalibrationPose& b) { return a.index < b.index; });
    if (c.poses.size() < 3)
        return Error::badInput(root.string() + ": " + std::to_string(c.poses.size()) +
                               " pose folder(s) (pose_NN), at least 3 needed");
    for (CalibrationPose& pose : c.poses)
        if (auto s = scanPose(c, pose); !s)
            return s.error();
    return c;
}

Expected<cv::Mat> loadPoseImage(const CalibrationCapture& capture, const CalibrationPose& pose,
                                View view) {
    auto img = readImage(pose.imagePath(view),
                         view == View::Left ? capture.leftSize() : capture.rightSize());
    if (!img)
        return img;
    return toGray8(*img);
}

Expected<std::vector<cv::Mat>> loadPoseGray(const CalibrationCapture& capture,
                                            const CalibrationPose& pose, View view) {
    Capture c;
    c.root = pose.dir;
    c.calib = capture.calib;
    c.gray = pose.gray;
    c.grayViews = pose.grayViews;
    return loadGray(c, view);
}

} // namespace vl::io
