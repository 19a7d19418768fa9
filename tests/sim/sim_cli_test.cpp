// `veinlight simulate`: the options, their errors and exit codes.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "hal/io/capture_dir.h"
#include "hal/sim/ground_truth.h"
#include "pipeline/base/expected.h"
#include "tests/support/test_support.h"

namespace vl::cli {
int runSimulate(int argc, char** argv);
} // namespace vl::cli

namespace {

int simulate(std::initializer_list<const char*> args) {
    // argv as a C program gets it: writable copies of the strings.
    std::vector<std::vector<char>> storage;
    storage.emplace_back(std::begin("simulate"), std::end("simulate"));
    for (const char* a : args)
        storage.emplace_back(a, a + std::strlen(a) + 1);
    std::vector<char*> argv;
    for (auto& a : storage)
        argv.push_back(a.data());
    return vl::cli::runSimulate(static_cast<int>(argv.size()), argv.data());
}

TEST(SimulateCommand, BadInputExitsWithTwo) {
    const std::string outPath = (vl::test::scratchDir("sim_cli_bad") / "c").string();
    const char* out = outPath.c_str();
    EXPECT_EQ(simulate({"--out", out}), 2);                   // no kind
    EXPECT_EQ(simulate({"--kind", "hand"}), 2);               // no out
    EXPECT_EQ(simulate({"--kind", "foot", "--out", out}), 2); // unknown kind
    EXPECT_EQ(simulate({"--kind", "hand", "--out", out, "--seed", "x"}), 2);
    EXPECT_EQ(simulate({"--kind", "hand", "--out", out, "--frames", "0"}), 2);
    EXPECT_EQ(simulate({"--kind", "hand", "--out", out, "--tilt", "10"}), 2); // plane only
    EXPECT_EQ(simulate({"--kind", "plane", "--out", out, "--tilt", "80"}), 2);
    EXPECT_EQ(simulate({"--kind", "calib", "--out", out, "--frames", "2"}), 2);
    EXPECT_EQ(simulate({"--kind", "calib", "--out", out, "--poses", "2"}), 2);
    EXPECT_EQ(simulate({"--kind", "hand", "--out", out, "--motion", "dance"}), 2);
    EXPECT_EQ(simulate({"--kind", "hand", "--out", out, "--camera-size", "640by480"}), 2);
    EXPECT_EQ(simulate({"--kind", "hand", "--out", out, "--bogus"}), 2);
    EXPECT_EQ(simulate({"--kind", "hand", "--out", out, "--without", "veins"}), 2);
    EXPECT_EQ(simulate({"--kind", "hand", "--out", out, "--without", "tendons,"}), 2);
    EXPECT_EQ(simulate({"--kind", "plane", "--out", out, "--without", "tendons"}), 2); // hand only
    EXPECT_EQ(simulate({"--kind", "plane", "--out", out, "--hand-turn", "90"}), 2);    // hand only
    EXPECT_EQ(simulate({"--kind", "hand", "--out", out, "--hand-turn", "400"}), 2);
    EXPECT_FALSE(std::filesystem::exists(outPath));
}

TEST(SimulateCommand, WritesAPlaneCaptureAndRefusesToOverwriteIt) {
    const auto out = vl::test::scratchDir("sim_cli_plane") / "c";
    const std::string o = out.string();
    ASSERT_EQ(simulate({"--kind", "plane", "--out", o.c_str(), "--tilt", "30", "--seed", "4",
                        "--camera-size", "320x256", "--projector-size", "320x180"}),
              0);
    auto c = vl::io::openCapture(out);
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_TRUE(std::filesystem::is_regular_file(out / "gt" / "scene.json"));
    // The plane's ground truth answers queries: what a pixel sees lies on a plane tilted 30 deg.
    auto gt = vl::sim::GroundTruth::load(out);
    ASSERT_TRUE(gt.ok()) << gt.error().message;
    EXPECT_EQ(gt->kind(), vl::sim::CaptureKind::Plane);
    const auto a = gt->skinAlongPixel(vl::io::View::Left, {100, 100});
    const auto b = gt->skinAlongPixel(vl::io::View::Right, {220, 180});
    ASSERT_TRUE(a && b);
    EXPECT_TRUE(a->onHand && b->onHand);
    EXPECT_NEAR(a->normal.dot(b->normal), 1.0, 1e-12);
    EXPECT_NEAR((b->point - a->point).dot(a->normal), 0.0, 1e-6);
    const auto rig = gt->rig();
    const cv::Vec3d axis =
        cv::normalize(cv::Vec3d(0, 0, 1) + rig.leftToRight.R.t() * cv::Vec3d(0, 0, 1));
    EXPECT_NEAR(std::acos(-a->normal.dot(axis)) * 180 / CV_PI, 30.0, 1.5); // ~ the rig's axis
    const auto near = gt->closestSkinPoint(a->point + 2.0 * a->normal);
    ASSERT_TRUE(near.has_value());
    EXPECT_NEAR(near->distance, -2.0, 1e-9); // 2 mm above the surface
    EXPECT_TRUE(gt->projectorPixel(vl::io::View::Left, {160, 128}).has_value());
    EXPECT_EQ(simulate({"--kind", "plane", "--out", o.c_str()}), 2);
}

} // namespace
