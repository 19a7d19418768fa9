// The calibration check on exact decoded views of a plane (no rendering): a true calibration
// holds, a moved one does not, and a curved scene skips the flatness test.
#include <functional>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "pipeline/calibration/calibration_check.h"
#include "tests/calibration/synthetic_views.h"

namespace vl::calibration {
namespace {

using structured_light::DecodedView;

geometry::Rig makeRig() {
    geometry::Rig rig;
    rig.left = test::syntheticCamera({640, 512}, 800.0, {-0.1, 0.05, 0.0, 0.0, 0.0});
    rig.right = test::syntheticCamera({640, 512}, 805.0, {-0.09, 0.04, 0.0, 0.0, 0.0});
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(0.0, 0.17, 0.0), R);
    rig.leftToRight = {R, cv::Vec3d(-60.0, 0.0, 5.0)};
    geometry::CameraModel P;
    P.size = {640, 360};
    P.K = cv::Matx33d(700, 0, 320, 0, 700, 180, 0, 0, 1);
    P.dist = {0.01, 0, 0, 0, 0};
    rig.projector = P;
    cv::Matx33d Rp;
    cv::Rodrigues(cv::Vec3d(0.0, 0.085, 0.0), Rp);
    rig.leftToProjector = geometry::RigidTransform{Rp, cv::Vec3d(-30.0, 0.0, 2.0)};
    return rig;
}

// Depth of the surface along a left-frame ray from origin o with direction d (unit).
using Surface = std::function<double(const cv::Vec3d& o, const cv::Vec3d& d)>;

// What a camera of the rig decodes looking at the surface: the exact projector coordinate per
// pixel, all flagged precise.
DecodedView decode(const geometry::Rig& rig, bool right, const Surface& surface) {
    const geometry::CameraModel& cam = right ? rig.right : rig.left;
    const geometry::RigidTransform toLeft =
        right ? rig.leftToRight.inverse() : geometry::RigidTransform{};
    DecodedView d;
    d.u.create(cam.size, CV_32F);
    d.v.create(cam.size, CV_32F);
    d.flags.create(cam.size, CV_8U);
    // All pixels' rays at once (one undistortPoints call rather than one per pixel).
    std::vector<cv::Point2f> pixels, normalized;
    for (int y = 0; y < cam.size.height; ++y)
        for (int x = 0; x < cam.size.width; ++x)
            pixels.emplace_back(static_cast<float>(x), static_cast<float>(y));
    cam.undistort(pixels, normalized);
    for (int y = 0; y < cam.size.height; ++y)
        for (int x = 0; x < cam.size.width; ++x) {
            const cv::Point2f& n = normalized[static_cast<size_t>(y * cam.size.width + x)];
            const cv::Vec3d dir = toLeft.R * cv::normalize(cv::Vec3d(n.x, n.y, 1.0));
            const cv::Vec3d o = toLeft.t;
            const double t = surface(o, dir);
            const cv::Point2d q = rig.projector->project(rig.leftToProjector->apply(o + t * dir));
            const bool in = rig.projector->contains(q, 1.0);
            d.u.at<float>(y, x) = in ? static_cast<float>(q.x) : NAN;
            d.v.at<float>(y, x) = in ? static_cast<float>(q.y) : NAN;
            d.flags.at<uint8_t>(y, x) =
                in ? DecodedView::kDecoded | DecodedView::kUPrecise | DecodedView::kVPrecise : 0;
        }
    return d;
}

Surface plane() {
    // Tilted 20 degrees, 300 mm ahead.
    const cv::Vec3d n = cv::normalize(cv::Vec3d(0.0, std::sin(0.35), -std::cos(0.35)));
    const cv::Vec3d p(0, 0, 300);
    return [=](const cv::Vec3d& o, const cv::Vec3d& d) { return n.dot(p - o) / n.dot(d); };
}

Surface sphere() {
    const cv::Vec3d c(0, 0, 420);
    const double r = 150;
    return [=](const cv::Vec3d& o, const cv::Vec3d& d) {
        const cv::Vec3d oc = o - c;
        const double b = oc.dot(d), q = oc.dot(oc) - r * r;
        return -b - std::sqrt(std::max(0.0, b * b - q));
    };
}

TEST(CalibrationCheck, TrueCalibrationHoldsOnAPlane) {
    const geometry::Rig rig = makeRig();
    const DecodedView l = decode(rig, false, plane()), r = decode(rig, true, plane());
    auto check = checkCalibration(rig, l, r);
    ASSERT_TRUE(check.ok()) << check.error().message;
    EXPECT_TRUE(check->holds);
    EXPECT_TRUE(check->sceneIsPlane);
    EXPECT_GT(check->stereoMatches, 1000);
    ASSERT_EQ(check->measures.size(), 4u);
    for (const CheckMeasure& m : check->measures)
        EXPECT_LT(m.stats.rms, 0.05) << m.name();
}

TEST(CalibrationCheck, AMovedProjectorOrCameraDoesNotHold) {
    const geometry::Rig rig = makeRig();
    const DecodedView l = decode(rig, false, plane()), r = decode(rig, true, plane());
    const auto turned = [](const geometry::RigidTransform& t, const cv::Vec3d& axis, double deg) {
        cv::Matx33d d;
        cv::Rodrigues(axis * (deg * CV_PI / 180.0), d);
        return geometry::RigidTransform{d * t.R, d * t.t};
    };
    geometry::Rig moved = rig;
    moved.leftToProjector = turned(*rig.leftToProjector, {0, 1, 0}, 0.15); // along the baseline
    auto check = checkCalibration(moved, l, r);
    ASSERT_TRUE(check.ok());
    EXPECT_FALSE(check->holds);
    ASSERT_FALSE(check->reasons.empty());
    EXPECT_NE(check->reasons[0].find("projector reprojection"), std::string::npos)
        << check->reasons[0];
    moved = rig;
    moved.leftToRight = turned(rig.leftToRight, {1, 0, 0}, 0.1);
    check = checkCalibration(moved, l, r);
    ASSERT_TRUE(check.ok());
    EXPECT_FALSE(check->holds);
    EXPECT_NE(check->reasons[0].find("epipolar left-right"), std::string::npos);
}

// The daemon's check on every skin scan limits the medians: a few wild points (a hand's
// silhouette, hairs) fail an RMS limit but not a median one; a moved camera fails both.
TEST(CalibrationCheck, MedianLimitsIgnoreAFewWildPointsButNotAMovedCamera) {
    const geometry::Rig rig = makeRig();
    const DecodedView l = decode(rig, false, sphere());
    DecodedView r = decode(rig, true, sphere());
    // Patches of the right view decode 24 projector rows off (a wrong bit), a few % of it.
    cv::Mat v = r.v;
    for (int y = 40; y < r.v.rows - 80; y += 100)
        for (const int x : {120, 360})
            v(cv::Rect(x, y, 40, 40)) += 24.0f;
    CalibrationCheckParams rms;
    CalibrationCheckParams median;
    median.statistic = CheckStatistic::Median;
    auto byRms = checkCalibration(rig, l, r, rms);
    auto byMedian = checkCalibration(rig, l, r, median);
    ASSERT_TRUE(byRms.ok() && byMedian.ok());
    EXPECT_FALSE(byRms->holds) << byRms->summary();
    EXPECT_TRUE(byMedian->holds) << byMedian->summary();
    EXPECT_NE(byMedian->summary().find("epipolar left-right median"), std::string::npos)
        << byMedian->summary();

    geometry::Rig moved = rig;
    cv::Matx33d d;
    cv::Rodrigues(cv::Vec3d(0.1 * CV_PI / 180.0, 0, 0), d); // the right camera turned 0.1 deg
    moved.leftToRight = {d * rig.leftToRight.R, d * rig.leftToRight.t};
    byMedian = checkCalibration(moved, l, r, median);
    ASSERT_TRUE(byMedian.ok());
    EXPECT_FALSE(byMedian->holds);
    ASSERT_FALSE(byMedian->reasons.empty());
    EXPECT_NE(byMedian->reasons[0].find("epipolar left-right: median"), std::string::npos)
        << byMedian->reasons[0];
}

TEST(CalibrationCheck, ACurvedSceneSkipsTheFlatnessTest) {
    const geometry::Rig rig = makeRig();
    const DecodedView l = decode(rig, false, sphere()), r = decode(rig, true, sphere());
    auto check = checkCalibration(rig, l, r);
    ASSERT_TRUE(check.ok()) << check.error().message;
    EXPECT_FALSE(check->sceneIsPlane);
    EXPECT_EQ(check->measures.size(), 3u);
    EXPECT_TRUE(check->holds);
}

TEST(CalibrationCheck, LeftViewAloneChecksTheProjector) {
    const geometry::Rig rig = makeRig();
    const DecodedView l = decode(rig, false, plane());
    auto check = checkCalibration(rig, l, DecodedView{});
    ASSERT_TRUE(check.ok()) << check.error().message;
    EXPECT_EQ(check->stereoMatches, 0);
    EXPECT_TRUE(check->holds);
    ASSERT_EQ(check->measures.size(), 2u); // epipolar left-projector, flatness
    geometry::Rig noProjector = rig;
    noProjector.projector.reset();
    EXPECT_FALSE(checkCalibration(noProjector, l, DecodedView{}).ok());
}

} // namespace
} // namespace vl::calibration
