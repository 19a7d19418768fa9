// calib.yaml: round trip, and the errors a service engineer would meet.
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "hal/io/atomic_file.h"
#include "hal/io/calib_file.h"
#include "tests/support/test_support.h"

namespace vl::io {
namespace {

geometry::Rig sampleRig() {
    geometry::Rig rig;
    rig.left.K = {2300, 0, 640, 0, 2301, 512, 0, 0, 1};
    rig.left.dist = {-0.1, 0.05, 0.001, -0.0005, 0.0};
    rig.left.size = {1280, 1024};
    rig.right = rig.left;
    rig.right.K(0, 2) = 630;
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(0.01, -0.28, 0.005), R);
    rig.leftToRight = {R, {-98.0, 0.5, 14.0}};
    geometry::CameraModel proj;
    proj.K = {1500, 0, 640, 0, 1500, 700, 0, 0, 1};
    proj.dist = {0.02, -0.01, 0, 0};
    proj.size = {1280, 720};
    rig.projector = proj;
    cv::Matx33d Rp;
    cv::Rodrigues(cv::Vec3d(0.0, -0.14, 0.0), Rp);
    rig.leftToProjector = geometry::RigidTransform{Rp, {-50.0, -30.0, 5.0}};
    return rig;
}

void writeText(const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p) << text;
}

TEST(CalibFile, RoundTripKeepsEveryNode) {
    const auto dir = test::scratchDir("calib_roundtrip");
    const geometry::Rig rig = sampleRig();
    ASSERT_TRUE(writeRig(dir / "calib.yaml", rig).ok());
    auto back = readRig(dir / "calib.yaml");
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->left.size, rig.left.size);
    EXPECT_EQ(back->left.dist, rig.left.dist);
    EXPECT_LT(cv::norm(back->leftToRight.R - rig.leftToRight.R), 1e-12);
    EXPECT_LT(cv::norm(back->leftToRight.t - rig.leftToRight.t), 1e-12);
    ASSERT_TRUE(back->hasProjector());
    EXPECT_EQ(back->projector->size, cv::Size(1280, 720));
    EXPECT_LT(cv::norm(back->leftToProjector->t - rig.leftToProjector->t), 1e-12);
}

TEST(CalibFile, WithoutProjectorIsARigWithoutProjector) {
    const auto dir = test::scratchDir("calib_noproj");
    geometry::Rig rig = sampleRig();
    rig.projector.reset();
    rig.leftToProjector.reset();
    ASSERT_TRUE(writeRig(dir / "calib.yaml", rig).ok());
    auto back = readRig(dir / "calib.yaml");
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_FALSE(back->hasProjector());
}

TEST(CalibFile, ErrorsNameFileAndNode) {
    const auto dir = test::scratchDir("calib_errors");
    const auto p = dir / "calib.yaml";
    auto missing = readRig(dir / "nope.yaml");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("nope.yaml"), std::string::npos);
    EXPECT_EQ(missing.error().exitStatus(), 2);

    std::string good = formatCalibYaml(sampleRig());
    // A distortion vector of length 6 is not an OpenCV model.
    std::string bad = good;
    const auto pos = bad.find("left_dist");
    ASSERT_NE(pos, std::string::npos);
    const auto dataPos = bad.find("data: [", pos);
    const auto colsPos = bad.find("cols: 5", pos);
    ASSERT_NE(colsPos, std::string::npos);
    bad.replace(colsPos, 7, "cols: 6");
    bad.insert(dataPos + 7, "0., ");
    writeText(p, bad);
    auto r = readRig(p);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("left_dist"), std::string::npos) << r.error().message;

    writeText(p, "%YAML:1.0\n---\nleft_K: [1, 2\n");
    r = readRig(p);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("calib.yaml"), std::string::npos) << r.error().message;

    // Projector intrinsics without its pose.
    geometry::Rig rig = sampleRig();
    CalibFile c;
    c.left = rig.left;
    c.right = rig.right;
    c.leftToRight = rig.leftToRight;
    c.projector = rig.projector;
    writeText(p, formatCalibYaml(c));
    r = readRig(p);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("proj_R"), std::string::npos) << r.error().message;
}

TEST(AtomicFile, OutputSetWritesNothingUntilCommit) {
    const auto dir = test::scratchDir("output_set");
    {
        OutputSet set(dir);
        ASSERT_TRUE(set.add("a.txt", "hello").ok());
        EXPECT_FALSE(std::filesystem::exists(dir / "a.txt"));
    }
    EXPECT_TRUE(std::filesystem::is_empty(dir)) << "abandoned set leaves no temporaries";
    OutputSet set(dir);
    ASSERT_TRUE(set.add("a.txt", "hello").ok());
    ASSERT_TRUE(set.commit().ok());
    EXPECT_TRUE(std::filesystem::exists(dir / "a.txt"));
}

} // namespace
} // namespace vl::io
