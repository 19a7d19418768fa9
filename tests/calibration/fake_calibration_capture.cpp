// fake_calibration_capture.cpp
#include "tests/calibration/fake_calibration_capture.h"

#include <string>

#include "hal/io/atomic_file.h"
#include "hal/io/calibration_capture.h"
#include "hal/io/capture_dir.h"

namespace vl::test {

std::filesystem::path writeFakeCalibrationCapture(const std::filesystem::path& root, int poses) {
    const cv::Size camera(64, 48), projector(64, 32);
    io::CalibFile calib;
    calib.leftSize = camera;
    calib.rightSize = camera;
    calib.projSize = projector;
    io::CaptureWriter top(root);
    (void)top.writeCalib(calib);
    (void)io::writeFileAtomically(root / "board.yaml",
                                  io::formatBoardYaml(calibration::Chessboard{9, 6, 20.0}));
    const structured_light::GrayCodeLayout layout(projector, 1);
    const cv::Mat grey(camera, CV_8UC1, cv::Scalar(128));
    for (int p = 0; p < poses; ++p) {
        char name[16];
        std::snprintf(name, sizeof name, "pose_%02d", p);
        io::CaptureWriter pose(root / name);
        (void)pose.writePatterns(layout);
        for (io::View v : {io::View::Left, io::View::Right}) {
            (void)io::writePngAtomically(root / name / (std::string(io::viewName(v)) + ".png"),
                                         grey);
            for (int i = 0; i < layout.patternCount(); ++i)
                (void)pose.writeGray(v, layout.patternAt(i), grey);
        }
    }
    return root;
}

} // namespace vl::test
