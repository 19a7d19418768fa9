// synthetic_images.cpp - see synthetic_images.h.
#include "tests/segmentation/synthetic_images.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace vl::segmentation::synthetic {

namespace {

std::vector<cv::Point> toInt(const std::vector<cv::Point2f>& p, int shift) {
    std::vector<cv::Point> out;
    for (const auto& q : p)
        out.emplace_back(cvRound(q.x * (1 << shift)), cvRound(q.y * (1 << shift)));
    return out;
}

} // namespace

Rendered render(const Scene& s, const std::vector<Vessel>& vessels) {
    constexpr int kShift = 4; // sub-pixel polyline coordinates
    cv::Mat1f absorb(s.size, 0.f);
    Rendered out;
    out.truth = cv::Mat1b(s.size, uint8_t{0});
    out.centreline = cv::Mat1b(s.size, uint8_t{0});
    for (const Vessel& v : vessels) {
        const auto pts = toInt(v.polyline, kShift);
        cv::Mat1f one(s.size, 0.f);
        cv::polylines(one, pts, false, cv::Scalar(v.contrast), std::max(1, cvRound(v.width)),
                      cv::LINE_AA, kShift);
        absorb = cv::max(absorb, one);
        cv::polylines(out.truth, pts, false, cv::Scalar(255), std::max(1, cvRound(v.width)),
                      cv::LINE_8, kShift);
        cv::polylines(out.centreline, pts, false, cv::Scalar(255), 1, cv::LINE_8, kShift);
    }
    if (s.blurSigma > 0)
        cv::GaussianBlur(absorb, absorb, cv::Size(), s.blurSigma);
    cv::Mat1f light(s.size, s.background);
    out.hand = cv::Mat1b(s.size, uint8_t{255});
    if (s.handAxes.width > 0) {
        out.hand.setTo(0);
        cv::ellipse(out.hand, cv::RotatedRect(s.handCentre, s.handAxes, 0.f), cv::Scalar(255), -1);
        cv::Mat1f soft;
        out.hand.convertTo(soft, CV_32F, 1.0 / 255);
        cv::GaussianBlur(soft, soft, cv::Size(), 3.0);
        light = s.outside + (s.background - s.outside) * soft;
        out.truth &= out.hand;
        out.centreline &= out.hand;
    }
    cv::Mat1f img = light.mul(1.f - absorb);
    cv::Mat1f noise(s.size);
    cv::RNG rng(s.seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, s.noise);
    img += noise;
    img.convertTo(out.image, CV_8U, 255.0);
    return out;
}

Vessel straight(cv::Point2f centre, float angleDeg, float length, float width, float contrast) {
    const float a = angleDeg * static_cast<float>(CV_PI) / 180.f;
    const cv::Point2f d(std::cos(a), std::sin(a));
    Vessel v;
    v.polyline = {centre - 0.5f * length * d, centre + 0.5f * length * d};
    v.width = width;
    v.contrast = contrast;
    return v;
}

} // namespace vl::segmentation::synthetic
