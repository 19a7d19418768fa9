// `veinlight calibrate projector` and `calibrate check` on bad input: exit status 2, one error
// line naming the file and the problem, no calib file written.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "hal/io/calib_file.h"
#include "tests/calibration/cli_runner.h"
#include "tests/calibration/fake_calibration_capture.h"
#include "tests/support/process.h"
#include "tests/support/test_support.h"

namespace vl::test {
namespace {

namespace fs = std::filesystem;

TEST(CalibrateProjectorCli, RefusesBadCapturesWithStatus2AndWritesNothing) {
    const fs::path dir = scratchDir("cli-projector-bad");
    const fs::path out = dir / "calib.yaml";
    // Boards nowhere in the images: every view is skipped with a warning, then too few remain.
    const fs::path blank = writeFakeCalibrationCapture(dir / "blank", 3);
    CliResult r = runVeinlight({"calibrate", "projector", blank.string(), "--out", out.string()});
    EXPECT_EQ(r.exitStatus, 2) << r.err;
    EXPECT_NE(r.err.find("pose_00/left.png: board not found, view skipped"), std::string::npos)
        << r.err;
    EXPECT_NE(lastLine(r.err).find("at least 3"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));

    const fs::path noBoard = writeFakeCalibrationCapture(dir / "noboard", 3);
    fs::remove(noBoard / "board.yaml");
    r = runVeinlight({"calibrate", "projector", noBoard.string(), "--out", out.string()});
    EXPECT_EQ(r.exitStatus, 2);
    EXPECT_EQ(lastLine(r.err), "veinlight calibrate projector: " +
                                   (noBoard / "board.yaml").string() + ": file not found");
    EXPECT_FALSE(fs::exists(out));

    r = runVeinlight({"calibrate", "projector", (dir / "nothing").string(), "--out", out.string()});
    EXPECT_EQ(r.exitStatus, 2);
    EXPECT_NE(r.err.find("not a directory"), std::string::npos);

    r = runVeinlight({"calibrate", "projector", blank.string()});
    EXPECT_EQ(r.exitStatus, 2);
    EXPECT_NE(r.err.find("missing --out"), std::string::npos);
    EXPECT_FALSE(fs::exists(out));
}

// Each file of a calibration capture cut in half, replaced by a YAML list or emptied: exit 2,
// the last line names the file, no calib.yaml written. A damaged image is not a view without a
// board (which is skipped with a warning): the capture itself is broken. (The Gray-code images
// are read only for views whose board was found, which this blank capture has none of;
// ProcessVeins' damaged-file test covers the reader they share.)
TEST(CalibrateProjectorCli, EveryFileOfTheCaptureDamagedIsBadInputNamingIt) {
    const fs::path dir = scratchDir("cli-projector-damaged");
    const fs::path out = dir / "calib.yaml";
    const fs::path capture = writeFakeCalibrationCapture(dir / "capture", 3);
    for (const std::string file : {"calib.yaml", "board.yaml", "pose_00/gray/patterns.yaml",
                                   "pose_01/left.png", "pose_02/right.png"}) {
        const fs::path path = capture / file;
        const std::string whole = readFile(path);
        ASSERT_FALSE(whole.empty()) << file;
        for (const auto& [what, bytes] : damagedCopies(whole)) {
            std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
            const CliResult r =
                runVeinlight({"calibrate", "projector", capture.string(), "--out", out.string()});
            EXPECT_EQ(r.exitStatus, 2) << file << " " << what << ": " << r.err;
            EXPECT_NE(lastLine(r.err).find(fs::path(file).filename().string()), std::string::npos)
                << file << " " << what << ": " << r.err;
            EXPECT_FALSE(fs::exists(out)) << file << " " << what;
        }
        std::ofstream(path, std::ios::binary | std::ios::trunc) << whole;
    }
}

TEST(CalibrateCheckCli, RefusesCapturesItCannotCheck) {
    const fs::path dir = scratchDir("cli-check-bad");
    // A calibration capture is not a scan capture (no gray/ at its root).
    const fs::path calib = writeFakeCalibrationCapture(dir / "calib", 3);
    CliResult r = runVeinlight({"calibrate", "check", calib.string()});
    EXPECT_EQ(r.exitStatus, 2) << r.err;
    EXPECT_NE(r.err.find("neither nir/ nor gray/"), std::string::npos) << r.err;
    // A scan whose calib.yaml has no projector.
    const fs::path scan = calib / "pose_00";
    fs::copy_file(calib / "calib.yaml", scan / "calib.yaml");
    r = runVeinlight({"calibrate", "check", scan.string()});
    EXPECT_EQ(r.exitStatus, 2) << r.err;
    EXPECT_NE(r.err.find("calib.yaml"), std::string::npos) << r.err;
    r = runVeinlight({"calibrate", "check"});
    EXPECT_EQ(r.exitStatus, 2);
    r = runVeinlight({"calibrate", "bogus"});
    EXPECT_EQ(r.exitStatus, 2);
}

} // namespace
} // namespace vl::test
