// The scan collector: frames by tag, completion only after the final check, abandonment on
// motion.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "daemon/service/scan_collector.h"

namespace vl::service {
namespace {

cv::Mat texture(cv::Size s, int shift) {
    cv::Mat m(s, CV_8UC1);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
            m.at<uint8_t>(y, x) =
                static_cast<uint8_t>(128 + 60 * std::sin((x + shift) * 0.08) * std::cos(y * 0.06));
    return m;
}

hal::TriggerTag tagFor(const ScanStep& s, uint16_t scan) {
    hal::TriggerTag t;
    t.kind = s.kind;
    t.pattern = static_cast<uint16_t>(s.pattern);
    t.scan = scan;
    return t;
}

TEST(ScanCollector, CompletesAfterTheFinalCheck) {
    const ScanPlan plan(structured_light::GrayCodeLayout({64, 32}, 4));
    const cv::Size size(160, 128);
    ScanCollector c(plan, size, 1.5);
    const cv::Mat img = texture(size, 0);
    int completed = 0;
    for (size_t i = 0; i < plan.steps().size(); ++i) {
        const auto e = c.accept(tagFor(plan.steps()[i], 7), img, img, static_cast<int64_t>(i));
        if (e == ScanCollector::Event::Completed) {
            ++completed;
            EXPECT_EQ(i + 1, plan.steps().size());
        }
        EXPECT_NE(e, ScanCollector::Event::Abandoned);
    }
    EXPECT_EQ(completed, 1);
    EXPECT_EQ(c.images().scanId, 7u);
    EXPECT_EQ(static_cast<int>(c.images().left.size()), plan.patternCount());
}

TEST(ScanCollector, AHandThatTurnedAtACheckAbandonsTheScan) {
    const ScanPlan plan(structured_light::GrayCodeLayout({64, 32}, 4));
    const cv::Size size(320, 256);
    ScanCollector c(plan, size, 1.5);
    const cv::Mat img = texture(size, 0);
    cv::Mat turned;
    cv::warpAffine(img, turned, cv::getRotationMatrix2D(cv::Point2f(160, 128), 8.0, 1.0), size,
                   cv::INTER_LINEAR, cv::BORDER_REFLECT);
    bool abandoned = false;
    for (size_t i = 0; i < plan.steps().size() && !abandoned; ++i) {
        const bool check = plan.steps()[i].kind == hal::TriggerTag::Kind::Check;
        abandoned = c.accept(tagFor(plan.steps()[i], 3), check ? turned : img, img, 0) ==
                    ScanCollector::Event::Abandoned;
    }
    EXPECT_TRUE(abandoned);
    EXPECT_LT(c.lastCheckMotionPx(), 1.5) << "the turn moved the middle of the view little";
}

TEST(ScanCollector, MotionAtACheckAbandonsTheScan) {
    const ScanPlan plan(structured_light::GrayCodeLayout({64, 32}, 4));
    const cv::Size size(320, 256);
    ScanCollector c(plan, size, 1.5);
    bool abandoned = false;
    for (size_t i = 0; i < plan.steps().size() && !abandoned; ++i) {
        // The hand slides 6 px after the first white.
        const cv::Mat img = texture(size, i == 0 ? 0 : 6);
        abandoned =
            c.accept(tagFor(plan.steps()[i], 3), img, img, 0) == ScanCollector::Event::Abandoned;
    }
    EXPECT_TRUE(abandoned);
    EXPECT_GT(c.lastCheckMotionPx(), 3.0);
}

} // namespace
} // namespace vl::service
