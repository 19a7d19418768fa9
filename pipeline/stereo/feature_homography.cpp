// feature_homography.cpp - see feature_homography.h.
#include "pipeline/stereo/feature_homography.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

namespace vl::stereo {

const char* featureKindName(FeatureKind kind) {
    switch (kind) {
    case FeatureKind::Orb:
        return "orb";
    case FeatureKind::Akaze:
        return "akaze";
    case FeatureKind::Sift:
        return "sift";
    }
    return "?";
}

namespace {

void stretch(const cv::Mat& in, cv::Mat& out) {
    std::vector<float> v;
    v.reserve(in.total());
    for (int y = 0; y < in.rows; ++y) {
        const float* p = in.ptr<float>(y);
        for (int x = 0; x < in.cols; ++x)
            if (p[x] == p[x])
                v.push_back(p[x]);
    }
    if (v.empty()) {
        out = cv::Mat::zeros(in.size(), CV_32F);
        return;
    }
    const auto at = [&](double q) {
        auto it = v.begin() + static_cast<long>(q * static_cast<double>(v.size() - 1));
        std::nth_element(v.begin(), it, v.end());
        return *it;
    };
    const float lo = at(0.01), hi = at(0.99);
    in.convertTo(out, CV_32F, 1.0 / std::max(1e-6f, hi - lo), -lo / std::max(1e-6f, hi - lo));
    cv::min(cv::max(out, 0.0), 1.0, out);
}

} // namespace

void fuseVeinFeatures(const cv::Mat& similarity, const cv::Mat& enhancement, cv::Mat& out) {
    cv::Mat a, b;
    stretch(similarity, a);
    stretch(enhancement, b);
    cv::Mat fused = 0.5 * a + 0.5 * b;
    fused.convertTo(out, CV_8U, 255.0);
}

Expected<FeatureHomography> estimateFeatureHomography(const StereoGeometry& g, FeatureKind kind,
                                                      const FeatureImage& left,
                                                      const FeatureImage& right, double threshold) {
    if (left.image.empty() || right.image.empty() || left.image.type() != CV_8UC1 ||
        right.image.type() != CV_8UC1)
        return Error::badInput("feature images: two CV_8UC1 images expected");
    const auto t0 = std::chrono::steady_clock::now();
    FeatureHomography out;
    try {
        cv::Ptr<cv::Feature2D> detector;
        int norm = cv::NORM_HAMMING;
        switch (kind) {
        case FeatureKind::Orb:
            detector = cv::ORB::create(2000);
            break;
        case FeatureKind::Akaze:
            detector = cv::AKAZE::create();
            break;
        case FeatureKind::Sift:
            detector = cv::SIFT::create();
            norm = cv::NORM_L2;
            break;
        }
        std::vector<cv::KeyPoint> kl, kr;
        cv::Mat dl, dr;
        detector->detectAndCompute(left.image, cv::noArray(), kl, dl);
        detector->detectAndCompute(right.image, cv::noArray(), kr, dr);
        out.leftKeypoints = static_cast<int>(kl.size());
        out.rightKeypoints = static_cast<int>(kr.size());
        if (kl.size() < 8 || kr.size() < 8)
            return Error::failed(std::string(featureKindName(kind)) + ": " +
                                 std::to_string(kl.size()) + " / " + std::to_string(kr.size()) +
                                 " keypoints: too few for a homography");
        cv::BFMatcher matcher(norm);
        std::vector<std::vector<cv::DMatch>> knn;
        matcher.knnMatch(dl, dr, knn, 2);
        std::vector<cv::Point2f> pl, pr;
        for (const auto& m : knn) {
            if (m.size() < 2 || m[0].distance > 0.8f * m[1].distance)
                continue;
            const cv::Point2f a = kl[static_cast<size_t>(m[0].queryIdx)].pt;
            const cv::Point2f b = kr[static_cast<size_t>(m[0].trainIdx)].pt;
            const cv::Point2d ia = cv::Point2d(a) * left.scale + left.offset;
            const cv::Point2d ib = cv::Point2d(b) * right.scale + right.offset;
            pl.push_back(cv::Point2f(g.rectify(Side::Left, ia)));
            pr.push_back(cv::Point2f(g.rectify(Side::Right, ib)));
        }
        out.matches = static_cast<int>(pl.size());
        if (pl.size() < 8)
            return Error::failed(std::string(featureKindName(kind)) + ": " +
                                 std::to_string(pl.size()) + " matches: too few for a homography");
        std::vector<uint8_t> inliers;
        const cv::Mat H = cv::findHomography(pl, pr, cv::RANSAC, threshold, inliers, 2000, 0.995);
        if (H.empty())
            return Error::failed(std::string(featureKindName(kind)) +
                                 ": RANSAC found no homography");
        out.inliers = static_cast<int>(std::count(inliers.begin(), inliers.end(), 1));
        out.transfer = TransferModel::homography(cv::Matx33d(H));
    } catch (const cv::Exception& e) {
        return Error::failed(std::string("feature homography: ") + e.what());
    }
    out.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace vl::stereo
