// Calibration captures: the spec's layout, and chessboards a corner detector finds where the
// ground truth says the corners are.
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "hal/io/calib_file.h"
#include "hal/io/capture_dir.h"
#include "hal/sim/ground_truth.h"
#include "tests/support/test_support.h"

namespace vl::sim {
namespace {

namespace fs = std::filesystem;

TEST(SimCalibCapture, HasTheLayoutAndTrueCorners) {
    CaptureSpec spec;
    spec.kind = CaptureKind::Calib;
    spec.seed = 6;
    spec.poses = 3;
    spec.cameraSize = {480, 384}; // squares of ~25 px: plenty for a corner detector
    spec.projectorSize = {320, 180};
    const fs::path dir = vl::test::scratchDir("sim_calib") / "calib";
    const Status s = renderCapture(spec, dir);
    ASSERT_TRUE(s.ok()) << s.error().message;

    auto calib = io::readCalibFile(dir / "calib.yaml");
    ASSERT_TRUE(calib.ok()) << calib.error().message;
    EXPECT_EQ(calib->leftSize, cv::Size(480, 384));
    EXPECT_EQ(calib->projSize, cv::Size(320, 180));
    EXPECT_FALSE(calib->left.has_value()); // cameras are calibrated from the board images
    cv::FileStorage board((dir / "board.yaml").string(), cv::FileStorage::READ);
    ASSERT_TRUE(board.isOpened());
    EXPECT_EQ(static_cast<int>(board["cols"]), 9);
    EXPECT_EQ(static_cast<int>(board["rows"]), 6);
    EXPECT_DOUBLE_EQ(static_cast<double>(board["square_mm"]), 12.0);

    auto gt = GroundTruth::load(dir);
    ASSERT_TRUE(gt.ok()) << gt.error().message;
    ASSERT_EQ(gt->boardPoses().size(), 3u);
    for (const TrueBoardPose& pose : gt->boardPoses()) {
        const fs::path p = dir / pose.folder;
        auto layout = io::readPatternsFile(p / "gray" / "patterns.yaml");
        ASSERT_TRUE(layout.ok()) << layout.error().message;
        for (const char* view : {"left", "right"})
            for (int i = 0; i < layout->patternCount(); ++i)
                EXPECT_TRUE(fs::is_regular_file(
                    p / "gray" / (std::string(view) + "_" + layout->patternAt(i).stem() + ".png")));
        for (io::View view : {io::View::Left, io::View::Right}) {
            auto img =
                io::readImage(p / (std::string(io::viewName(view)) + ".png"), cv::Size(480, 384));
            ASSERT_TRUE(img.ok()) << img.error().message;
            std::vector<cv::Point2f> corners;
            ASSERT_TRUE(cv::findChessboardCorners(*img, {9, 6}, corners))
                << p << " " << io::viewName(view);
            cv::cornerSubPix(*img, corners, {5, 5}, {-1, -1},
                             {cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-3});
            const auto& truth = view == io::View::Left ? pose.left : pose.right;
            ASSERT_EQ(truth.size(), corners.size());
            // OpenCV may list the corners from either end.
            double forward = 0, backward = 0;
            for (size_t i = 0; i < corners.size(); ++i) {
                forward += cv::norm(cv::Point2d(corners[i]) - truth[i]);
                backward += cv::norm(cv::Point2d(corners[i]) - truth[truth.size() - 1 - i]);
            }
            const double mean = std::min(forward, backward) / static_cast<double>(corners.size());
            EXPECT_LT(mean, 0.15) << p << " " << io::viewName(view);
        }
    }
    // The true rig is in gt/ for scoring the calibration.
    auto rig = io::readRig(dir / "gt" / "calib.yaml");
    ASSERT_TRUE(rig.ok());
    EXPECT_TRUE(rig->hasProjector());
}

} // namespace
} // namespace vl::sim
