// Accuracy of the whole skin scan on full-size simulated captures with ground truth (hal/sim):
// planes at 0-30 degrees of tilt (the seed paper's Fig. 20) and a hand. Label slow: each
// capture takes the simulator several seconds. Printed figures go into the report.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "hal/io/capture_dir.h"
#include "hal/sim/capture_renderer.h"
#include "hal/sim/ground_truth.h"
#include "pipeline/structured_light/skin_scanner.h"
#include "tests/support/test_support.h"

namespace vl::structured_light {
namespace {

namespace fs = std::filesystem;

struct Scanned {
    io::Capture capture;
    geometry::Rig rig;
    std::unique_ptr<SkinScanner> scanner;
    std::shared_ptr<const SkinModel> model;
};

// Renders a capture (Gray codes only) and scans it as `veinlight process` does.
Scanned renderAndScan(const sim::CaptureSpec& spec, const std::string& name) {
    Scanned s;
    const fs::path dir = test::scratchDir("skin_accuracy_" + name) / "capture";
    const auto r = sim::renderCapture(spec, dir);
    EXPECT_TRUE(r.ok()) << r.error().message;
    auto capture = io::openCapture(dir);
    EXPECT_TRUE(capture.ok()) << capture.error().message;
    s.capture = *capture;
    auto rig = s.capture.calib.rig("calib.yaml");
    EXPECT_TRUE(rig.ok());
    s.rig = *rig;
    auto left = io::loadGray(s.capture, io::View::Left);
    auto right = io::loadGray(s.capture, io::View::Right);
    EXPECT_TRUE(left.ok() && right.ok());
    s.scanner = std::make_unique<SkinScanner>(s.rig, *s.capture.gray, StructuredLightParams{});
    auto model = s.scanner->scan(*left, *right);
    EXPECT_TRUE(model.ok()) << model.error().message;
    if (model)
        s.model = *model;
    return s;
}

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
}

TEST(SkinAccuracy, PlanesFromZeroToThirtyDegrees) {
    std::printf("tilt  points   RMS to fitted plane  RMS to true plane  (mm)\n");
    for (const double tilt : {0.0, 10.0, 20.0, 30.0}) {
        sim::CaptureSpec spec;
        spec.kind = sim::CaptureKind::Plane;
        spec.seed = 11;
        spec.tiltDeg = tilt;
        spec.writeNir = false;
        const Scanned s = renderAndScan(spec, "plane_" + std::to_string(static_cast<int>(tilt)));
        ASSERT_TRUE(s.model) << tilt;
        const auto& points = s.scanner->cloud().points;
        ASSERT_GT(points.size(), 500000u) << tilt;
        // Least-squares plane: the smallest principal axis of the points.
        cv::Mat m(static_cast<int>(points.size()), 3, CV_64F);
        for (size_t i = 0; i < points.size(); ++i) {
            m.at<double>(static_cast<int>(i), 0) = points[i].x;
            m.at<double>(static_cast<int>(i), 1) = points[i].y;
            m.at<double>(static_cast<int>(i), 2) = points[i].z;
        }
        const cv::PCA pca(m, cv::Mat(), cv::PCA::DATA_AS_ROW);
        const cv::Vec3d normal(pca.eigenvectors.row(2)), mean(pca.mean);
        double fitted = 0;
        for (const auto& p : points) {
            const double d = (cv::Vec3d(p.x, p.y, p.z) - mean).dot(normal);
            fitted += d * d;
        }
        fitted = std::sqrt(fitted / static_cast<double>(points.size()));
        auto gt = sim::GroundTruth::load(s.capture.root);
        ASSERT_TRUE(gt.ok()) << gt.error().message;
        double truth = 0;
        int n = 0;
        for (size_t i = 0; i < points.size(); i += 97, ++n) {
            const auto near = gt->closestSkinPoint({points[i].x, points[i].y, points[i].z});
            ASSERT_TRUE(near.has_value());
            truth += near->distance * near->distance;
        }
        truth = std::sqrt(truth / n);
        std::printf("%4.0f  %7zu  %19.4f  %17.4f\n", tilt, points.size(), fitted, truth);
        EXPECT_LT(fitted, 0.25) << "the seed paper's figure, tilt " << tilt;
        EXPECT_LT(fitted, 0.1) << "the aim, tilt " << tilt;
        EXPECT_LT(truth, 0.1) << "against the true plane, tilt " << tilt;
    }
}

TEST(SkinAccuracy, Hand) {
    sim::CaptureSpec spec;
    spec.kind = sim::CaptureKind::Hand;
    spec.seed = 5;
    spec.writeNir = false;
    const Scanned s = renderAndScan(spec, "hand");
    ASSERT_TRUE(s.model);
    auto gt = sim::GroundTruth::load(s.capture.root);
    ASSERT_TRUE(gt.ok()) << gt.error().message;
    auto view = gt->view(io::View::Left);
    ASSERT_TRUE(view.ok()) << view.error().message;
    const cv::Mat lit = view->handMask & view->projectorLit;
    const cv::Mat& depth = s.scanner->cloud().leftDepth;

    // Points on the lit hand pixels of the left view, and their distance to the true skin.
    std::vector<cv::Point2f> pixels;
    int litCount = 0;
    for (int y = 0; y < lit.rows; ++y)
        for (int x = 0; x < lit.cols; ++x) {
            if (!lit.at<uint8_t>(y, x))
                continue;
            ++litCount;
            if (!std::isnan(depth.at<float>(y, x)))
                pixels.emplace_back(static_cast<float>(x), static_cast<float>(y));
        }
    ASSERT_GT(litCount, 100000);
    std::vector<cv::Point2f> rays;
    s.rig.left.undistort(pixels, rays);
    std::vector<double> errors;
    for (size_t i = 0; i < pixels.size(); i += 11) {
        const float z =
            depth.at<float>(static_cast<int>(pixels[i].y), static_cast<int>(pixels[i].x));
        const auto near = gt->closestSkinPoint({rays[i].x * z, rays[i].y * z, z});
        ASSERT_TRUE(near.has_value());
        errors.push_back(std::abs(near->distance));
    }
    const double coverage = static_cast<double>(pixels.size()) / litCount;
    const double med = median(errors);
    std::sort(errors.begin(), errors.end());
    std::printf("hand: %d lit hand pixels, points on %.2f %%; distance to the true skin: median "
                "%.4f mm, 95th percentile %.4f mm, max %.3f mm\n",
                litCount, 100 * coverage, med, errors[errors.size() * 95 / 100], errors.back());
    EXPECT_GE(coverage, 0.90);
    EXPECT_LE(med, 0.2);

    // Vein depth through the skin model against the truth (what the stereo engineer asks).
    std::vector<double> depthErrors;
    for (const auto& vein : gt->veins())
        for (const auto& p : vein.points) {
            const auto ours = s.model->skinAbove(p);
            const auto truthNear = gt->closestSkinPoint(p);
            if (!ours || !truthNear || !truthNear->onHand)
                continue;
            depthErrors.push_back(std::abs(ours->distance - truthNear->distance));
        }
    ASSERT_GT(depthErrors.size(), 100u);
    std::sort(depthErrors.begin(), depthErrors.end());
    std::printf("vein depth below the skin model vs truth: %zu points, median error %.4f mm, "
                "95th percentile %.4f mm\n",
                depthErrors.size(), depthErrors[depthErrors.size() / 2],
                depthErrors[depthErrors.size() * 95 / 100]);
    EXPECT_LT(depthErrors[depthErrors.size() / 2], 0.1);
}

} // namespace
} // namespace vl::structured_light
