// Our description of OpenCV's Gray-code scheme against OpenCV's own pattern generator.
#include <gtest/gtest.h>
#include <opencv2/structured_light.hpp>

#include "pipeline/structured_light/opencv_gray_code.h"

namespace vl::structured_light {
namespace {

TEST(OpenCvGrayCode, AxesReproduceOpenCvsPatterns) {
    for (const cv::Size proj : {cv::Size(1024, 768), cv::Size(200, 120)}) {
        const auto scheme = OpenCvGrayCode::forProjector(proj);
        auto cvPattern = cv::structured_light::GrayCodePattern::create(proj.width, proj.height);
        std::vector<cv::Mat> generated;
        ASSERT_TRUE(cvPattern->generate(generated));
        ASSERT_EQ(static_cast<int>(generated.size()) + 2, scheme.patternCount());
        for (size_t i = 0; i < generated.size(); ++i) {
            const bool columns = static_cast<int>(i) < 2 * scheme.columns.bits;
            const GrayAxis& axis = columns ? scheme.columns : scheme.rows;
            const int k = static_cast<int>(columns ? i : i - 2 * scheme.columns.bits) / 2;
            const bool positive = i % 2 == 0;
            int mismatches = 0;
            for (int y = 0; y < proj.height; ++y)
                for (int x = 0; x < proj.width; ++x) {
                    const bool white = axis.isWhite(columns ? x : y, k) == positive;
                    mismatches += (generated[i].at<uint8_t>(y, x) != 0) != white;
                }
            EXPECT_EQ(mismatches, 0) << proj << " pattern " << i;
        }
    }
}

TEST(OpenCvGrayCode, ReordersIntoLayoutOrder) {
    const auto scheme = OpenCvGrayCode::forProjector({16, 8}); // 4 + 3 bits
    std::vector<cv::Mat> cvOrder;
    for (int i = 0; i < scheme.patternCount(); ++i)
        cvOrder.emplace_back(2, 2, CV_8UC1, cv::Scalar(i));
    auto ours = scheme.toLayoutOrder(cvOrder);
    ASSERT_TRUE(ours.ok());
    EXPECT_EQ(ours->at(0).at<uint8_t>(0, 0), scheme.patternCount() - 2); // white
    EXPECT_EQ(ours->at(1).at<uint8_t>(0, 0), scheme.patternCount() - 1); // black
    EXPECT_EQ(ours->at(2).at<uint8_t>(0, 0), 0);                         // col 0 pos
    EXPECT_FALSE(scheme.toLayoutOrder(std::span(cvOrder).first(3)).ok());
}

} // namespace
} // namespace vl::structured_light
