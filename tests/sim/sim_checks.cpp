// sim_checks.cpp
#include "tests/sim/sim_checks.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "hal/io/calib_file.h"
#include "hal/io/capture_dir.h"
#include "hal/sim/ground_truth.h"
#include "hal/sim/truth_files.h"
#include "tests/support/test_support.h"

namespace vl::sim::test {

namespace fs = std::filesystem;

CaptureSpec smallHandSpec(uint64_t seed) {
    CaptureSpec s;
    s.kind = CaptureKind::Hand;
    s.seed = seed;
    s.cameraSize = {640, 512};
    s.projectorSize = {640, 360};
    return s;
}

fs::path cachedCapture(const std::string& name, const CaptureSpec& spec) {
    std::error_code ec;
    const auto stamp = fs::last_write_time("/proc/self/exe", ec).time_since_epoch().count();
    const fs::path dir =
        vl::test::binaryDir() / "test-scratch" / "sim_cache" / (name + "-" + std::to_string(stamp));
    if (fs::is_directory(dir, ec))
        return dir;
    // Rendered beside it and renamed into place: test processes run in parallel, and one must
    // never read a capture another is still writing. If two render it, the first rename wins
    // and the other copy is dropped (both are the same capture).
    const fs::path fresh = dir.string() + ".rendering-" + std::to_string(::getpid());
    fs::remove_all(fresh, ec);
    const Status s = renderCapture(spec, fresh);
    EXPECT_TRUE(s.ok()) << s.error().message;
    fs::rename(fresh, dir, ec);
    if (ec)
        fs::remove_all(fresh, ec);
    EXPECT_TRUE(fs::is_directory(dir, ec)) << dir;
    return dir;
}

namespace {

// Linear triangulation from normalised coordinates: P1 = [I | 0], P2 = [R | T].
cv::Vec3d triangulate(const cv::Point2d& a, const cv::Point2d& b,
                      const geometry::RigidTransform& lr) {
    cv::Matx44d A;
    const cv::Matx34d P1(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0);
    const cv::Matx34d P2(lr.R(0, 0), lr.R(0, 1), lr.R(0, 2), lr.t[0], lr.R(1, 0), lr.R(1, 1),
                         lr.R(1, 2), lr.t[1], lr.R(2, 0), lr.R(2, 1), lr.R(2, 2), lr.t[2]);
    for (int c = 0; c < 4; ++c) {
        A(0, c) = a.x * P1(2, c) - P1(0, c);
        A(1, c) = a.y * P1(2, c) - P1(1, c);
        A(2, c) = b.x * P2(2, c) - P2(0, c);
        A(3, c) = b.y * P2(2, c) - P2(1, c);
    }
    cv::Matx41d w;
    cv::Matx44d u, vt;
    cv::SVD::compute(A, w, u, vt);
    return {vt(3, 0) / vt(3, 3), vt(3, 1) / vt(3, 3), vt(3, 2) / vt(3, 3)};
}

} // namespace

TriangulationResult triangulateTrueCentrelines(const fs::path& capture, int frame) {
    TriangulationResult r;
    auto rig = io::readRig(capture / "calib.yaml");
    EXPECT_TRUE(rig.ok()) << rig.error().message;
    if (!rig)
        return r;
    char name[16];
    std::snprintf(name, sizeof name, "%04d", frame);
    const fs::path dir = frame == 0 ? capture / "gt" : capture / "gt" / "frames" / name;
    auto veins = readVeinsJson(dir / "veins.json");
    auto lines = readCentrelinesJson(dir / "centrelines_2d.json");
    EXPECT_TRUE(veins.ok() && lines.ok());
    if (!veins || !lines)
        return r;
    double sum = 0;
    for (size_t i = 0; i < veins->size(); ++i) {
        const auto& L = (*lines)[0].at(i);
        const auto& R = (*lines)[1].at(i);
        for (size_t k = 0; k < (*veins)[i].points.size(); ++k) {
            if (!L.at(k) || !R.at(k))
                continue;
            const cv::Point2d a = rig->left.undistort(*L[k]);
            const cv::Point2d b = rig->right.undistort(*R[k]);
            const double e = cv::norm(triangulate(a, b, rig->leftToRight) - (*veins)[i].points[k]);
            r.maxErrorMm = std::max(r.maxErrorMm, e);
            sum += e;
            ++r.points;
        }
    }
    r.meanErrorMm = r.points ? sum / r.points : 0;
    return r;
}

DecodeResult decodeAgainstTruth(const fs::path& capture, int step) {
    DecodeResult r;
    auto cap = io::openCapture(capture);
    EXPECT_TRUE(cap.ok()) << (cap ? "" : cap.error().message);
    if (!cap)
        return r;
    auto images = io::loadGray(*cap, io::View::Left);
    auto gt = GroundTruth::load(capture);
    EXPECT_TRUE(images.ok() && gt.ok());
    if (!images || !gt)
        return r;
    auto truth = gt->view(io::View::Left);
    EXPECT_TRUE(truth.ok());
    if (!truth)
        return r;
    const structured_light::GrayCodeLayout& layout = *cap->gray;
    const auto& img = *images;
    const int mu = layout.pixelsPerCode();
    int within = 0, exact = 0;
    for (int y = 0; y < img[0].rows; y += step)
        for (int x = 0; x < img[0].cols; x += step) {
            if (!truth->handMask.at<uint8_t>(y, x) || !truth->projectorLit.at<uint8_t>(y, x))
                continue;
            const auto want = gt->projectorPixel(io::View::Left, {double(x), double(y)});
            if (!want)
                continue; // the ground-truth mask and the exact query disagree at a shadow edge
            ++r.litHandPixels;
            if (img[0].at<uint8_t>(y, x) - img[1].at<uint8_t>(y, x) < 10)
                continue; // not decodable: counts as a failure
            int index = 2;
            int error[2] = {0, 0}; // in stripes
            const double wantXY[2] = {want->x, want->y};
            for (int axis = 0; axis < 2; ++axis) {
                const structured_light::GrayAxis& a = axis == 0 ? layout.columns() : layout.rows();
                uint32_t gray = 0;
                for (int k = 0; k < a.bits; ++k, index += 2)
                    gray =
                        (gray << 1) | (img[static_cast<size_t>(index)].at<uint8_t>(y, x) >
                                               img[static_cast<size_t>(index) + 1].at<uint8_t>(y, x)
                                           ? 1u
                                           : 0u);
                const int stripe =
                    static_cast<int>(structured_light::GrayAxis::fromGray(gray)) - a.shift;
                // Projector pixel j spans [j - 0.5, j + 0.5) (pixel centres at integers), so
                // stripe s spans [s mu - 0.5, (s + 1) mu - 0.5).
                const int trueStripe = static_cast<int>(std::floor((wantXY[axis] + 0.5) / mu));
                error[axis] = std::abs(stripe - trueStripe);
            }
            if (error[0] <= 1 && error[1] <= 1)
                ++within;
            if (error[0] == 0 && error[1] == 0)
                ++exact;
        }
    if (r.litHandPixels > 0) {
        r.withinOneStripe = static_cast<double>(within) / r.litHandPixels;
        r.exactStripe = static_cast<double>(exact) / r.litHandPixels;
    }
    return r;
}

RidgeResult ridgeFilterDice(const fs::path& capture) {
    RidgeResult r;
    auto nir = io::readImage(capture / "nir" / "left_0000.png");
    auto hand = io::readImage(capture / "gt" / "left_hand_mask.png");
    auto veins = io::readImage(capture / "gt" / "left_vein_mask.png");
    EXPECT_TRUE(nir.ok() && hand.ok() && veins.ok());
    if (!nir || !hand || !veins)
        return r;
    r.veinPixels = cv::countNonZero(*veins);
    cv::Mat f;
    nir->convertTo(f, CV_32F);
    const double scale = nir->cols / 1280.0; // the same physical scales at any resolution
    for (double sigmaFull : {3.0, 5.0, 8.0}) {
        const double sigma = sigmaFull * scale;
        cv::Mat g, dxx, dyy, dxy;
        cv::GaussianBlur(f, g, cv::Size(), sigma);
        cv::Sobel(g, dxx, CV_32F, 2, 0, 3);
        cv::Sobel(g, dyy, CV_32F, 0, 2, 3);
        cv::Sobel(g, dxy, CV_32F, 1, 1, 3);
        // Every threshold at once: sort the hand's pixels by response, sweep from the top.
        std::vector<std::pair<float, bool>> inside;
        for (int y = 0; y < f.rows; ++y)
            for (int x = 0; x < f.cols; ++x) {
                if (!hand->at<uint8_t>(y, x))
                    continue;
                const float a = dxx.at<float>(y, x), b = dyy.at<float>(y, x),
                            c = dxy.at<float>(y, x);
                const float l1 = 0.5f * (a + b + std::sqrt((a - b) * (a - b) + 4 * c * c));
                inside.emplace_back(l1, veins->at<uint8_t>(y, x) != 0); // dark ridge: l1 > 0
            }
        std::sort(inside.begin(), inside.end(),
                  [](const auto& p, const auto& q) { return p.first > q.first; });
        int tp = 0;
        for (size_t i = 0; i < inside.size() && inside[i].first > 0; ++i) {
            tp += inside[i].second ? 1 : 0;
            const double dice = 2.0 * tp / (static_cast<double>(i + 1) + r.veinPixels);
            if (dice > r.bestDice) {
                r.bestDice = dice;
                r.bestSigma = sigmaFull;
            }
        }
    }
    return r;
}

} // namespace vl::sim::test
