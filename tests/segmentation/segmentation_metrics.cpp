// segmentation_metrics.cpp - see segmentation_metrics.h. Test code: plain OpenCV is fine here.
#include "tests/segmentation/segmentation_metrics.h"

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

namespace vl::segmentation::metrics {

BinaryScores compare(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& fov) {
    CV_Assert(predicted.size() == truth.size() && predicted.type() == CV_8UC1 &&
              truth.type() == CV_8UC1);
    BinaryScores s;
    for (int y = 0; y < truth.rows; ++y) {
        const uint8_t* p = predicted.ptr<uint8_t>(y);
        const uint8_t* t = truth.ptr<uint8_t>(y);
        const uint8_t* f = fov.empty() ? nullptr : fov.ptr<uint8_t>(y);
        for (int x = 0; x < truth.cols; ++x) {
            if (f && !f[x])
                continue;
            const bool pv = p[x] != 0, tv = t[x] != 0;
            s.tp += pv && tv;
            s.fp += pv && !tv;
            s.tn += !pv && !tv;
            s.fn += !pv && tv;
        }
    }
    const double n = static_cast<double>(s.tp + s.fp + s.tn + s.fn);
    s.accuracy = n > 0 ? static_cast<double>(s.tp + s.tn) / n : 0;
    s.sensitivity =
        s.tp + s.fn > 0 ? static_cast<double>(s.tp) / static_cast<double>(s.tp + s.fn) : 0;
    s.specificity =
        s.tn + s.fp > 0 ? static_cast<double>(s.tn) / static_cast<double>(s.tn + s.fp) : 0;
    s.dice = 2 * s.tp + s.fp + s.fn > 0
                 ? 2.0 * static_cast<double>(s.tp) / static_cast<double>(2 * s.tp + s.fp + s.fn)
                 : 1.0;
    return s;
}

double auc(const cv::Mat1f& score, const cv::Mat& truth, const cv::Mat& fov) {
    std::vector<std::pair<float, bool>> v;
    v.reserve(static_cast<size_t>(score.total()));
    for (int y = 0; y < score.rows; ++y)
        for (int x = 0; x < score.cols; ++x)
            if (fov.empty() || fov.at<uint8_t>(y, x))
                v.emplace_back(score(y, x), truth.at<uint8_t>(y, x) != 0);
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    // Mann-Whitney U with average ranks for ties.
    double rankSumPos = 0;
    long pos = 0;
    size_t i = 0;
    while (i < v.size()) {
        size_t j = i;
        long posHere = 0;
        while (j < v.size() && v[j].first == v[i].first) {
            posHere += v[j].second;
            ++j;
        }
        const double avgRank = 0.5 * static_cast<double>(i + 1 + j);
        rankSumPos += avgRank * static_cast<double>(posHere);
        pos += posHere;
        i = j;
    }
    const double neg = static_cast<double>(v.size()) - static_cast<double>(pos);
    if (pos == 0 || neg == 0)
        return 0.5;
    const double p = static_cast<double>(pos);
    return (rankSumPos - p * (p + 1) / 2) / (p * neg);
}

cv::Mat1b centerlineOf(const cv::Mat& lines) {
    cv::Mat1b bin = lines > 0, thin;
    cv::ximgproc::thinning(bin, thin, cv::ximgproc::THINNING_ZHANGSUEN);
    return thin;
}

double recallWithin(const cv::Mat& reference, const cv::Mat& found, double tolerancePx,
                    const cv::Mat& fov) {
    cv::Mat1b notFound = found == 0;
    cv::Mat1f dist;
    cv::distanceTransform(notFound, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    long total = 0, hit = 0;
    for (int y = 0; y < reference.rows; ++y)
        for (int x = 0; x < reference.cols; ++x) {
            if (!reference.at<uint8_t>(y, x) || (!fov.empty() && !fov.at<uint8_t>(y, x)))
                continue;
            ++total;
            hit += dist(y, x) <= tolerancePx;
        }
    return total > 0 ? static_cast<double>(hit) / static_cast<double>(total) : 0.0;
}

cv::Mat1b drawCenterlines(const CenterlineGraph& graph, cv::Size size, bool withFaint) {
    cv::Mat1b out(size, uint8_t{0});
    for (const CenterlineBranch& b : graph.branches) {
        if (b.faint && !withFaint)
            continue;
        const auto pts = graph.pointsOf(b);
        for (size_t i = 1; i < pts.size(); ++i)
            cv::line(out, pts[i - 1].position, pts[i].position, cv::Scalar(255), 1, cv::LINE_8);
    }
    return out;
}

} // namespace vl::segmentation::metrics
