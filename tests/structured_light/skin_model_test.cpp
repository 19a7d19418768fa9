// The skin model's queries against an analytic surface (a sphere seen by a distorted camera).
#include <cmath>

#include <gtest/gtest.h>

#include "pipeline/structured_light/skin_model.h"
#include "pipeline/structured_light/skin_reconstructor.h"

namespace vl::structured_light {
namespace {

const cv::Vec3d kCentre(10, -5, 420);
constexpr double kRadius = 70;

geometry::CameraModel camera() {
    geometry::CameraModel c;
    c.size = {640, 512};
    c.K = cv::Matx33d(1150, 0, 322, 0, 1150, 255, 0, 0, 1);
    c.dist = {-0.12, 0.08, 0.0005, -0.0003, 0.0};
    return c;
}

std::optional<cv::Vec3d> sphereHit(const cv::Vec3d& o, const cv::Vec3d& d) {
    const cv::Vec3d oc = o - kCentre;
    const double b = oc.dot(d), c = oc.dot(oc) - kRadius * kRadius, disc = b * b - c;
    if (disc < 0)
        return std::nullopt;
    return o + (-b - std::sqrt(disc)) * d;
}

// The depth map a perfect reconstruction of the sphere would give, minus `hole`.
SkinCloud sphereCloud(const geometry::CameraModel& cam, cv::Rect hole = {}) {
    SkinCloud cloud;
    cloud.leftDepth.create(cam.size, CV_32F);
    cloud.leftDepth.setTo(std::numeric_limits<float>::quiet_NaN());
    std::vector<cv::Point2f> pixels, rays;
    for (int y = 0; y < cam.size.height; ++y)
        for (int x = 0; x < cam.size.width; ++x)
            pixels.emplace_back(static_cast<float>(x), static_cast<float>(y));
    cam.undistort(pixels, rays); // one batch: per-pixel calls would take most of the test
    for (int y = 0; y < cam.size.height; ++y)
        for (int x = 0; x < cam.size.width; ++x) {
            if (hole.contains({x, y}))
                continue;
            const cv::Point2f& r = rays[static_cast<size_t>(y * cam.size.width + x)];
            const auto hit = sphereHit({0, 0, 0}, cv::normalize(cv::Vec3d(r.x, r.y, 1.0)));
            if (!hit)
                continue;
            cloud.leftDepth.at<float>(y, x) = static_cast<float>((*hit)[2]);
            cloud.points.emplace_back(static_cast<float>((*hit)[0]), static_cast<float>((*hit)[1]),
                                      static_cast<float>((*hit)[2]));
        }
    cloud.stats.leftPoints = static_cast<int>(cloud.points.size());
    return cloud;
}

TEST(SkinModel, AnswersOnASphere) {
    const auto cam = camera();
    const SkinModel model = SkinModel::build(sphereCloud(cam), cam, SkinModelParams{});
    ASSERT_FALSE(model.empty());
    int asked = 0;
    for (int y = 60; y < 460; y += 37)
        for (int x = 60; x < 600; x += 41) {
            const auto truth = sphereHit({0, 0, 0}, cam.ray({double(x), double(y)}));
            if (!truth || cv::norm(*truth - kCentre - cv::Vec3d(0, 0, -kRadius)) > 0.8 * kRadius)
                continue; // away from the silhouette
            ++asked;
            const cv::Vec3d n = cv::normalize(*truth - kCentre);
            const auto seen = model.atPixel({double(x), double(y)});
            ASSERT_TRUE(seen.has_value());
            // Bilinear between nodes 1.5 mm apart on a curved surface: up to 0.02 mm near the
            // silhouette (h^2 z'' / 8).
            EXPECT_LT(cv::norm(seen->point - *truth), 0.04);
            // A vein 3 mm below the skin, and a point 2 mm above it.
            for (const double depth : {3.0, -2.0}) {
                const cv::Vec3d p = *truth - depth * n;
                const auto above = model.skinAbove(p);
                ASSERT_TRUE(above.has_value()) << x << "," << y;
                EXPECT_NEAR(above->distance, depth, 0.04);
                EXPECT_LT(cv::norm(above->point - *truth), 0.06);
                EXPECT_GT(above->normal.dot(n), std::cos(1.0 * CV_PI / 180));
            }
            // A projector-like ray from beside the camera towards the true point.
            const cv::Vec3d origin(45, 35, -2);
            const auto hit = model.alongRay(origin, *truth - origin);
            ASSERT_TRUE(hit.has_value());
            EXPECT_LT(cv::norm(hit->point - *truth), 0.04);
            EXPECT_NEAR(hit->distance, cv::norm(*truth - origin), 0.04);
        }
    EXPECT_GT(asked, 40);
}

// The first crossing from in front of the surface to behind it, in plain half-millimetre steps
// along the whole ray (what SkinModel::alongRay did before its steps grew where the surface
// cannot be), refined by bisection.
std::optional<cv::Vec3d> marchedHit(const SkinModel& model, const geometry::CameraModel& cam,
                                    const cv::Vec3d& origin, const cv::Vec3d& direction) {
    const cv::Vec3d d = cv::normalize(direction);
    const auto gap = [&](double t, double& value) {
        const cv::Vec3d x = origin + t * d;
        if (!(x[2] > 0))
            return false;
        const auto s = model.atPixel(cam.project(x));
        if (!s)
            return false;
        value = s->point[2] - x[2];
        return true;
    };
    double prevT = 0, prevF = 0;
    bool havePrev = false;
    for (double t = 0; t < 800; t += 0.5) {
        double f = 0;
        if (!gap(t, f)) {
            havePrev = false;
            continue;
        }
        if (havePrev && prevF > 0 && f <= 0) {
            double a = prevT, b = t;
            for (int k = 0; k < 60; ++k) {
                const double mid = 0.5 * (a + b);
                double fm = 0;
                if (!gap(mid, fm))
                    break;
                (fm > 0 ? a : b) = mid;
            }
            return origin + 0.5 * (a + b) * d;
        }
        prevT = t;
        prevF = f;
        havePrev = true;
    }
    return std::nullopt;
}

// alongRay's long steps (off the surface, and far in front of it) never step over a hit: on
// a fan of projector-like rays it finds what the plain march finds, hit for hit, on the
// sphere alone (rays past its silhouette) and on the sphere in front of a wall (a cliff of
// 60 mm between neighbouring nodes at the silhouette, rays grazing it).
TEST(SkinModel, AlongRayFindsTheHitsOfAPlainHalfMillimetreMarch) {
    const auto cam = camera();
    SkinCloud sphere = sphereCloud(cam);
    SkinCloud walled = sphere;
    for (int y = 0; y < cam.size.height; ++y)
        for (int x = 0; x < cam.size.width; ++x) {
            float& z = walled.leftDepth.at<float>(y, x);
            if (!(z == z)) { // the wall at z = 480 where the sphere is not
                const cv::Vec3d r = cam.ray({double(x), double(y)});
                const cv::Vec3d p = r * (480.0 / r[2]);
                z = 480.0f;
                walled.points.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]),
                                           static_cast<float>(p[2]));
            }
        }
    walled.stats.leftPoints = static_cast<int>(walled.points.size());
    for (const SkinCloud* cloud : {&sphere, &walled}) {
        const SkinModel model = SkinModel::build(*cloud, cam, SkinModelParams{});
        ASSERT_FALSE(model.empty());
        const cv::Vec3d origin(45, 35, -2);
        int hits = 0, misses = 0;
        for (double y = -110; y <= 110; y += 7.3)
            for (double x = -140; x <= 140; x += 9.1) {
                const cv::Vec3d direction = cv::Vec3d(x, y, 420) - origin;
                const auto expected = marchedHit(model, cam, origin, direction);
                const auto found = model.alongRay(origin, direction);
                ASSERT_EQ(found.has_value(), expected.has_value())
                    << (cloud == &sphere ? "sphere" : "walled") << ", ray to " << x << "," << y;
                if (!expected) {
                    ++misses;
                    continue;
                }
                ++hits;
                EXPECT_LT(cv::norm(found->point - *expected), 1e-3) << x << "," << y;
            }
        EXPECT_GT(hits, 300);
        if (cloud == &sphere) {
            EXPECT_GT(misses, 100);
        }
    }
}

TEST(SkinModel, RefusesOutsideTheScanAndFillsSmallHoles) {
    const auto cam = camera();
    const cv::Rect hole(300, 240, 10, 10);
    const SkinModel model = SkinModel::build(sphereCloud(cam, hole), cam, SkinModelParams{});
    const auto truth = sphereHit({0, 0, 0}, cam.ray({305, 245}));
    ASSERT_TRUE(truth.has_value());
    const auto filled = model.atPixel({305, 245});
    ASSERT_TRUE(filled.has_value()) << "a 10-pixel hole is filled";
    EXPECT_LT(cv::norm(filled->point - *truth), 0.1);
    // Beyond the sphere's silhouette there is no skin.
    EXPECT_FALSE(model.atPixel({5, 5}).has_value());
    EXPECT_FALSE(model.skinAbove({-200, -150, 420}).has_value());
    // Too far below the skin to be a vein of this surface.
    EXPECT_FALSE(model.skinAbove(*truth + cv::Vec3d(0, 0, 45)).has_value());
    // A ray that misses the sphere.
    EXPECT_FALSE(model.alongRay({0, 0, 0}, {1, 0, 0.1}).has_value());
    EXPECT_TRUE(SkinModel().empty());
    EXPECT_FALSE(SkinModel().skinAbove({0, 0, 400}).has_value());
}

TEST(SkinModel, BuildsFromPointsAlone) {
    const auto cam = camera();
    const SkinCloud cloud = sphereCloud(cam);
    const SkinModel fromPoints = SkinModel::build(cloud.points, cam, SkinModelParams{});
    const SkinModel fromCloud = SkinModel::build(cloud, cam, SkinModelParams{});
    ASSERT_FALSE(fromPoints.empty());
    EXPECT_NEAR(fromPoints.validNodes(), fromCloud.validNodes(), 0.02 * fromCloud.validNodes());
    const auto a = fromPoints.atPixel({320, 250}), b = fromCloud.atPixel({320, 250});
    ASSERT_TRUE(a && b);
    EXPECT_LT(cv::norm(a->point - b->point), 0.01);
}

} // namespace
} // namespace vl::structured_light
