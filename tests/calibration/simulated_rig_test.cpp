// Simulated rigs with an exact truth (hal/sim, `veinlight simulate --kind calib`): calibration
// captures rendered in the spec layout with gt/calib.yaml beside them, calibrated by the CLI as
// an engineer would, and compared with the truth.
//   cameras: focal length error <= 0.3 %, baseline error <= 0.3 mm, rotation error <= 0.1 deg;
//   projector: rotation error <= 0.1 deg, reprojection error median <= 0.3 px.
#include <cmath>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>

#include "hal/io/calib_file.h"
#include "hal/sim/capture_renderer.h"
#include "tests/calibration/cli_runner.h"
#include "tests/calibration/synthetic_views.h"
#include "tests/support/test_support.h"

namespace vl::test {
namespace {

namespace fs = std::filesystem;

// A calibration capture of 8 poses per seed, rendered once per test run (a few minutes each)
// and shared by the tests that read it.
const fs::path& calibCapture(uint64_t seed) {
    static std::map<uint64_t, fs::path> rendered;
    auto it = rendered.find(seed);
    if (it != rendered.end())
        return it->second;
    const fs::path dir = scratchDir("sim-calib-" + std::to_string(seed)) / "CALIB";
    sim::CaptureSpec spec;
    spec.kind = sim::CaptureKind::Calib;
    spec.seed = seed;
    spec.poses = 8;
    const Status s = sim::renderCapture(spec, dir);
    EXPECT_TRUE(s.ok()) << s.error().message;
    return rendered.emplace(seed, dir).first->second;
}

double focalErrorPct(const geometry::CameraModel& got, const geometry::CameraModel& truth) {
    return 100.0 *
           std::max(std::abs(got.fx() / truth.fx() - 1.0), std::abs(got.fy() / truth.fy() - 1.0));
}

struct Figures {
    double leftFocalPct, rightFocalPct, projFocalPct, baselineMm, cameraRotDeg, projRotDeg,
        projTransMm;
};

Figures compare(const geometry::Rig& got, const geometry::Rig& truth) {
    Figures f{};
    f.leftFocalPct = focalErrorPct(got.left, truth.left);
    f.rightFocalPct = focalErrorPct(got.right, truth.right);
    f.baselineMm = std::abs(got.baselineMm() - truth.baselineMm());
    f.cameraRotDeg = rotationErrorDeg(got.leftToRight.R, truth.leftToRight.R);
    if (got.hasProjector() && truth.hasProjector()) {
        f.projFocalPct = focalErrorPct(*got.projector, *truth.projector);
        f.projRotDeg = rotationErrorDeg(got.leftToProjector->R, truth.leftToProjector->R);
        f.projTransMm = cv::norm(got.leftToProjector->t - truth.leftToProjector->t);
    }
    return f;
}

void print(const char* what, const Figures& f) {
    std::printf("%s: focal error left %.3f %% right %.3f %%, baseline error %.3f mm, camera "
                "rotation error %.4f deg; projector focal error %.3f %%, rotation error %.4f deg, "
                "translation error %.3f mm\n",
                what, f.leftFocalPct, f.rightFocalPct, f.baselineMm, f.cameraRotDeg, f.projFocalPct,
                f.projRotDeg, f.projTransMm);
}

class SimulatedRig : public ::testing::TestWithParam<uint64_t> {};

TEST_P(SimulatedRig, ProjectorCommandCalibratesEverythingWithinTheLimits) {
    const uint64_t seed = GetParam();
    const fs::path calib = calibCapture(seed);
    auto truth = io::readRig(calib / "gt" / "calib.yaml");
    ASSERT_TRUE(truth.ok()) << truth.error().message;
    const fs::path out = calib.parent_path() / "calib.yaml";
    const CliResult r =
        runVeinlight({"calibrate", "projector", calib.string(), "--out", out.string(), "--json"});
    ASSERT_EQ(r.exitStatus, 0) << r.err << r.out;
    std::printf("%s", r.out.c_str());
    const auto j = nlohmann::json::parse(lastLine(r.out));
    auto got = io::readRig(out);
    ASSERT_TRUE(got.ok()) << got.error().message;
    ASSERT_TRUE(got->hasProjector());
    const Figures f = compare(*got, *truth);
    print(("seed " + std::to_string(seed)).c_str(), f);
    std::printf("seed %llu: projector reprojection median %.4f px, rms %.4f px\n",
                static_cast<unsigned long long>(seed), j["median_projector_px"].get<double>(),
                j["rms_projector"].get<double>());
    EXPECT_LE(f.leftFocalPct, 0.3);
    EXPECT_LE(f.rightFocalPct, 0.3);
    EXPECT_LE(f.baselineMm, 0.3);
    EXPECT_LE(f.cameraRotDeg, 0.1);
    EXPECT_LE(f.projRotDeg, 0.1);
    EXPECT_LE(j["median_projector_px"].get<double>(), 0.3);
}

INSTANTIATE_TEST_SUITE_P(Seeds, SimulatedRig, ::testing::Values(1u, 2u));

// The same images through `calibrate cameras` (globs over the poses' board images).
TEST(SimulatedRigCameras, CamerasCommandOnThePoseImages) {
    const fs::path calib = calibCapture(1);
    auto truth = io::readRig(calib / "gt" / "calib.yaml");
    ASSERT_TRUE(truth.ok()) << truth.error().message;
    const fs::path out = calib.parent_path() / "cameras.yaml";
    // The board as the capture's board.yaml describes it.
    cv::FileStorage fs((calib / "board.yaml").string(), cv::FileStorage::READ);
    const std::string board = std::to_string(static_cast<int>(fs["cols"])) + "x" +
                              std::to_string(static_cast<int>(fs["rows"]));
    const double square = static_cast<double>(fs["square_mm"]);
    const CliResult c =
        runVeinlight({"calibrate", "cameras", "--left", (calib / "pose_*" / "left.png").string(),
                      "--right", (calib / "pose_*" / "right.png").string(), "--board", board,
                      "--square", std::to_string(square), "--out", out.string(), "--json"});
    ASSERT_EQ(c.exitStatus, 0) << c.err << c.out;
    auto got = io::readRig(out);
    ASSERT_TRUE(got.ok()) << got.error().message;
    const Figures f = compare(*got, *truth);
    print("cameras command, seed 1", f);
    EXPECT_LE(f.leftFocalPct, 0.3);
    EXPECT_LE(f.rightFocalPct, 0.3);
    EXPECT_LE(f.baselineMm, 0.3);
    EXPECT_LE(f.cameraRotDeg, 0.1);
}

// Camera nodes present in CALIB/calib.yaml are kept exactly: the capture of seed 1 again (its
// pose folders linked), with the true camera nodes in its calib.yaml.
TEST(SimulatedRigCameras, KeepsTheCameraNodesOfTheCapture) {
    const fs::path source = calibCapture(1);
    const fs::path calib = scratchDir("sim-rig-kept") / "CALIB";
    fs::create_directories(calib);
    fs::copy_file(source / "board.yaml", calib / "board.yaml");
    for (const auto& e : fs::directory_iterator(source))
        if (e.path().filename().string().rfind("pose_", 0) == 0)
            fs::create_directory_symlink(e.path(), calib / e.path().filename());
    auto trueRig = io::readRig(source / "gt" / "calib.yaml");
    ASSERT_TRUE(trueRig.ok());
    io::CalibFile withCameras;
    withCameras.left = trueRig->left;
    withCameras.right = trueRig->right;
    withCameras.leftToRight = trueRig->leftToRight;
    withCameras.projSize = trueRig->projector->size;
    ASSERT_TRUE(io::writeCalibFile(calib / "calib.yaml", withCameras).ok());
    auto given = io::readCalibFile(calib / "calib.yaml");
    ASSERT_TRUE(given.ok() && given->left && given->right && given->leftToRight);
    const fs::path out = calib.parent_path() / "calib.yaml";
    const CliResult r =
        runVeinlight({"calibrate", "projector", calib.string(), "--out", out.string()});
    ASSERT_EQ(r.exitStatus, 0) << r.err << r.out;
    auto got = io::readRig(out);
    ASSERT_TRUE(got.ok() && got->hasProjector());
    EXPECT_EQ(got->left.K, given->left->K);
    EXPECT_EQ(got->right.dist, given->right->dist);
    EXPECT_EQ(got->leftToRight.t, given->leftToRight->t);
    const Figures f = compare(*got, *trueRig);
    print("true cameras kept, seed 1", f);
    EXPECT_LE(f.projRotDeg, 0.1);
}

fs::path renderPlane(const std::string& name, uint64_t seed, double tiltDeg) {
    const fs::path dir = scratchDir(name) / "SCAN";
    sim::CaptureSpec spec;
    spec.kind = sim::CaptureKind::Plane;
    spec.seed = seed;
    spec.tiltDeg = tiltDeg;
    spec.writeNir = false;
    const Status s = sim::renderCapture(spec, dir);
    EXPECT_TRUE(s.ok()) << s.error().message;
    return dir;
}

// `calibrate check` on a scan of a flat target: the true calibration holds, one that is off by
// a tenth of a degree in the projector or a twentieth in the right camera does not, and so does
// the one the projector command calibrated for the same rig.
TEST(SimulatedCheck, TellsAHoldingCalibrationFromAMovedOne) {
    const fs::path scan = renderPlane("sim-check", 1, 20.0);
    auto truth = io::readRig(scan / "calib.yaml");
    ASSERT_TRUE(truth.ok()) << truth.error().message;
    CliResult r = runVeinlight({"calibrate", "check", scan.string(), "--json"});
    std::printf("%s", r.out.c_str());
    EXPECT_EQ(r.exitStatus, 0) << r.err;
    EXPECT_TRUE(nlohmann::json::parse(lastLine(r.out))["holds"].get<bool>());

    const auto turned = [](const geometry::RigidTransform& t, const cv::Vec3d& axis, double deg) {
        cv::Matx33d d;
        cv::Rodrigues(cv::normalize(axis) * (deg * CV_PI / 180.0), d);
        return geometry::RigidTransform{d * t.R, d * t.t};
    };
    geometry::Rig movedProjector = *truth;
    movedProjector.leftToProjector = turned(*truth->leftToProjector, {0, 1, 0}, 0.1);
    geometry::Rig movedRight = *truth;
    movedRight.leftToRight = turned(truth->leftToRight, {1, 0, 0}, 0.05);
    for (const auto& [what, rig] : {std::pair{"projector turned 0.1 deg", movedProjector},
                                    std::pair{"right camera turned 0.05 deg", movedRight}}) {
        const fs::path file = scan.parent_path() / "moved.yaml";
        ASSERT_TRUE(io::writeRig(file, rig).ok());
        r = runVeinlight({"calibrate", "check", scan.string(), "--calib", file.string(), "--json"});
        std::printf("%s:\n%s", what, r.out.c_str());
        EXPECT_EQ(r.exitStatus, 1) << what << ": " << r.err;
        EXPECT_FALSE(nlohmann::json::parse(lastLine(r.out))["holds"].get<bool>()) << what;
        EXPECT_NE(r.err.find("does not hold"), std::string::npos) << r.err;
    }

    // Calibrated from a calibration capture of the same simulated rig, checked on the plane.
    const fs::path calib = calibCapture(1);
    auto calibTruth = io::readRig(calib / "gt" / "calib.yaml");
    ASSERT_TRUE(calibTruth.ok());
    if (cv::norm(calibTruth->leftToRight.t - truth->leftToRight.t) > 1e-9)
        GTEST_SKIP() << "the simulator's calib and plane captures of seed 1 are different rigs";
    const fs::path ours = calib.parent_path() / "ours.yaml";
    r = runVeinlight({"calibrate", "projector", calib.string(), "--out", ours.string()});
    ASSERT_EQ(r.exitStatus, 0) << r.err;
    r = runVeinlight({"calibrate", "check", scan.string(), "--calib", ours.string(), "--json"});
    std::printf("our calibration:\n%s", r.out.c_str());
    EXPECT_EQ(r.exitStatus, 0) << r.err;
}

} // namespace
} // namespace vl::test
