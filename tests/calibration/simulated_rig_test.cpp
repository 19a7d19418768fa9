// Simulated rigs with an exact truth (hal/sim, `veinlight simulate --kind calib`): calibration
// captures rendered in the spec layout with gt/calib.yaml beside them, calibrated by the CLI as
// an engineer would, and compared with the truth.
//   cameras: focal length error <= 0.3 %, baseline error <= 0.3 mm, rotation error <= 0.1 deg;
//   projector: rotation error <= 0.1 deg, reprojection error median <= 0.3 px.
#include <cmath>
#include <cstdio>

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

// A calibration capture of 8 poses of a seed's rig. Each test renders its own under its own
// name: ctest runs every test as a process of its own, in parallel, so nothing is shared.
fs::path renderCalib(const std::string& name, uint64_t seed) {
    const fs::path dir = scratchDir(name) / "CALIB";
    sim::CaptureSpec spec;
    spec.kind = sim::CaptureKind::Calib;
    spec.seed = seed;
    spec.poses = 8;
    const Status s = sim::renderCapture(spec, dir);
    EXPECT_TRUE(s.ok()) << s.error().message;
    return dir;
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

// `calibrate projector` on a capture without camera nodes: everything calibrated, compared with
// gt/calib.yaml against the limits.
void projectorCommandWithinLimits(const fs::path& calib, uint64_t seed) {
    SCOPED_TRACE("calibrate projector, seed " + std::to_string(seed));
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
    print(("calibrate projector, seed " + std::to_string(seed)).c_str(), f);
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

// The same board images through `calibrate cameras` (globs over the poses' images).
void camerasCommandWithinLimits(const fs::path& calib) {
    SCOPED_TRACE("calibrate cameras");
    auto truth = io::readRig(calib / "gt" / "calib.yaml");
    ASSERT_TRUE(truth.ok()) << truth.error().message;
    const fs::path out = calib.parent_path() / "cameras.yaml";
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
    print("calibrate cameras", f);
    EXPECT_LE(f.leftFocalPct, 0.3);
    EXPECT_LE(f.rightFocalPct, 0.3);
    EXPECT_LE(f.baselineMm, 0.3);
    EXPECT_LE(f.cameraRotDeg, 0.1);
}

// Camera nodes present in CALIB/calib.yaml are kept exactly: the same capture (its pose folders
// linked) with the true camera nodes in its calib.yaml.
void keepsTheCameraNodes(const fs::path& source) {
    SCOPED_TRACE("camera nodes kept");
    const fs::path calib = source.parent_path() / "KEPT";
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
    const fs::path out = source.parent_path() / "kept.yaml";
    const CliResult r =
        runVeinlight({"calibrate", "projector", calib.string(), "--out", out.string()});
    ASSERT_EQ(r.exitStatus, 0) << r.err << r.out;
    EXPECT_NE(r.out.find("cameras: kept"), std::string::npos);
    auto got = io::readRig(out);
    ASSERT_TRUE(got.ok() && got->hasProjector());
    EXPECT_EQ(got->left.K, trueRig->left.K);
    EXPECT_EQ(got->right.dist, trueRig->right.dist);
    EXPECT_EQ(got->leftToRight.t, trueRig->leftToRight.t);
    const Figures f = compare(*got, *trueRig);
    print("true cameras kept", f);
    EXPECT_LE(f.projRotDeg, 0.1);
}

fs::path renderPlane(const fs::path& dir, uint64_t seed, double tiltDeg) {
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
// a tenth of a degree in the projector or a twentieth in the right camera does not (also with
// --per-scan, the daemon's settings), and the one `calibrate projector` made from the
// calibration capture of the same rig holds.
void checkOnAPlane(const fs::path& calib, uint64_t seed) {
    SCOPED_TRACE("calibrate check");
    const fs::path scan = renderPlane(calib.parent_path() / "SCAN", seed, 20.0);
    auto truth = io::readRig(scan / "calib.yaml");
    ASSERT_TRUE(truth.ok()) << truth.error().message;
    CliResult r = runVeinlight({"calibrate", "check", scan.string(), "--json"});
    std::printf("true calibration:\n%s", r.out.c_str());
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
        // The daemon's check on every scan (medians, a quarter of the pixels) sees it too.
        r = runVeinlight({"calibrate", "check", scan.string(), "--calib", file.string(),
                          "--per-scan", "--json"});
        EXPECT_EQ(r.exitStatus, 1) << what << " (--per-scan): " << r.out << r.err;
    }
    r = runVeinlight({"calibrate", "check", scan.string(), "--per-scan", "--json"});
    EXPECT_EQ(r.exitStatus, 0) << "the true calibration (--per-scan): " << r.out << r.err;

    auto calibTruth = io::readRig(calib / "gt" / "calib.yaml");
    ASSERT_TRUE(calibTruth.ok());
    if (cv::norm(calibTruth->leftToRight.t - truth->leftToRight.t) > 1e-9) {
        ADD_FAILURE() << "the simulator's calib and plane captures of one seed are different rigs";
        return;
    }
    r = runVeinlight({"calibrate", "check", scan.string(), "--calib",
                      (calib.parent_path() / "calib.yaml").string(), "--json"});
    std::printf("our calibration:\n%s", r.out.c_str());
    EXPECT_EQ(r.exitStatus, 0) << r.err;
}

// Seed 1 end to end (one rendering shared by the steps: a capture takes minutes to render).
TEST(SimulatedRig, Seed1CalibratesWithinTheLimitsAndChecks) {
    const fs::path calib = renderCalib("sim-seed1", 1);
    projectorCommandWithinLimits(calib, 1);
    camerasCommandWithinLimits(calib);
    keepsTheCameraNodes(calib);
    checkOnAPlane(calib, 1);
}

TEST(SimulatedRig, Seed2CalibratesWithinTheLimits) {
    projectorCommandWithinLimits(renderCalib("sim-seed2", 2), 2);
}

} // namespace
} // namespace vl::test
