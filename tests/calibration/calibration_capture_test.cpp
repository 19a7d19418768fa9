// The calibration capture reader: the spec layout accepted, every deviation refused with the
// file and the problem named.
#include <fstream>

#include <gtest/gtest.h>

#include "hal/io/atomic_file.h"
#include "hal/io/calibration_capture.h"
#include "tests/calibration/fake_calibration_capture.h"
#include "tests/support/test_support.h"

namespace vl::io {
namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name, int poses = 3) {
    return test::writeFakeCalibrationCapture(test::scratchDir(name) / "CALIB", poses);
}

std::string errorOf(const fs::path& root) {
    auto c = openCalibrationCapture(root);
    EXPECT_FALSE(c.ok());
    if (c.ok())
        return "";
    EXPECT_EQ(c.error().kind, ErrorKind::BadInput);
    return c.error().message;
}

void writeText(const fs::path& p, const std::string& text) {
    std::ofstream(p) << text;
}

TEST(CalibrationCapture, OpensTheSpecLayout) {
    const fs::path root = fresh("cc-ok", 4);
    fs::create_directories(root / "gt"); // the simulator's truth beside the data: not ours
    writeText(root / "gt" / "scene.json", "{}");
    auto c = openCalibrationCapture(root);
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(c->poses.size(), 4u);
    EXPECT_EQ(c->poses[2].name(), "pose_02");
    EXPECT_EQ(c->board.cols, 9);
    EXPECT_EQ(c->board.squareMm, 20.0);
    EXPECT_EQ(c->projectorSize(), cv::Size(64, 32));
    EXPECT_TRUE(c->poses[0].hasGrayView(View::Right));
    auto img = loadPoseImage(*c, c->poses[1], View::Right);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_EQ(img->size(), cv::Size(64, 48));
    auto gray = loadPoseGray(*c, c->poses[1], View::Left);
    ASSERT_TRUE(gray.ok()) << gray.error().message;
    EXPECT_EQ(static_cast<int>(gray->size()), c->poses[1].gray.patternCount());
}

TEST(CalibrationCapture, RefusesWhatTheSpecDoesNotAllow) {
    {
        const fs::path r = fresh("cc-no-board");
        fs::remove(r / "board.yaml");
        EXPECT_NE(errorOf(r).find("board.yaml: file not found"), std::string::npos);
    }
    {
        const fs::path r = fresh("cc-square-board");
        writeText(r / "board.yaml", formatBoardYaml(calibration::Chessboard{7, 7, 20.0}));
        const std::string e = errorOf(r);
        EXPECT_NE(e.find("board.yaml"), std::string::npos) << e;
        EXPECT_NE(e.find("7x7"), std::string::npos) << e;
    }
    {
        const fs::path r = fresh("cc-board-type");
        writeText(r / "board.yaml", "%YAML:1.0\ncols: 9\nrows: six\nsquare_mm: 20\n");
        EXPECT_NE(errorOf(r).find("'rows' must be an integer"), std::string::npos);
    }
    {
        const fs::path r = fresh("cc-no-proj-size");
        CalibFile c;
        c.leftSize = cv::Size(64, 48);
        c.rightSize = cv::Size(64, 48);
        ASSERT_TRUE(writeCalibFile(r / "calib.yaml", c).ok());
        EXPECT_NE(errorOf(r).find("missing 'proj_size'"), std::string::npos);
    }
    {
        const fs::path r = fresh("cc-two-poses", 2);
        EXPECT_NE(errorOf(r).find("2 pose folder(s) (pose_NN), at least 3 needed"),
                  std::string::npos);
    }
    {
        const fs::path r = fresh("cc-bad-name");
        fs::create_directories(r / "pose_3");
        EXPECT_NE(errorOf(r).find("pose_3: unexpected entry"), std::string::npos);
    }
    {
        const fs::path r = fresh("cc-extra-file");
        writeText(r / "pose_01" / "notes.txt", "x");
        EXPECT_NE(errorOf(r).find("pose_01/notes.txt: unexpected entry"), std::string::npos);
    }
    {
        const fs::path r = fresh("cc-no-right");
        fs::remove(r / "pose_02" / "right.png");
        EXPECT_NE(errorOf(r).find("pose_02/right.png: missing"), std::string::npos);
    }
    {
        const fs::path r = fresh("cc-gray-incomplete");
        fs::remove(r / "pose_00" / "gray" / "left_col_02_neg.png");
        EXPECT_NE(errorOf(r).find("pose_00/gray/left_col_02_neg.png: missing"), std::string::npos);
    }
    {
        const fs::path r = fresh("cc-no-left-gray");
        for (const auto& e : fs::directory_iterator(r / "pose_01" / "gray"))
            if (e.path().filename().string().rfind("left_", 0) == 0)
                fs::remove(e.path());
        EXPECT_NE(errorOf(r).find("the left set is required"), std::string::npos);
    }
    {
        const fs::path r = fresh("cc-gray-proj-size");
        writeText(r / "pose_01" / "gray" / "patterns.yaml",
                  formatPatternsYaml(structured_light::GrayCodeLayout({128, 32}, 1)));
        EXPECT_NE(errorOf(r).find("disagrees with calib.yaml"), std::string::npos);
    }
}

TEST(CalibrationCapture, RefusesAnImageOfTheWrongSize) {
    const fs::path r = fresh("cc-image-size");
    ASSERT_TRUE(
        writePngAtomically(r / "pose_01" / "left.png", cv::Mat(40, 60, CV_8UC1, cv::Scalar(0)))
            .ok());
    auto c = openCalibrationCapture(r);
    ASSERT_TRUE(c.ok());
    auto img = loadPoseImage(*c, c->poses[1], View::Left);
    ASSERT_FALSE(img.ok());
    EXPECT_NE(img.error().message.find("pose_01/left.png: size 60x40, expected 64x48"),
              std::string::npos)
        << img.error().message;
}

} // namespace
} // namespace vl::io
