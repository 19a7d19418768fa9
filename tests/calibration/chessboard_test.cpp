// The board: object point order and the boards refused.
#include <gtest/gtest.h>

#include "pipeline/calibration/chessboard.h"
#include "pipeline/calibration/error_stats.h"

namespace vl::calibration {
namespace {

TEST(Chessboard, ObjectPointsAreRowMajor) {
    const Chessboard b{4, 3, 25.0};
    const auto p = b.objectPoints();
    ASSERT_EQ(p.size(), 12u);
    EXPECT_EQ(p[1], cv::Point3f(25, 0, 0));
    EXPECT_EQ(p[4], cv::Point3f(0, 25, 0));
    EXPECT_EQ(p[11], cv::Point3f(75, 50, 0));
}

TEST(Chessboard, RefusesAmbiguousAndTinyBoards) {
    EXPECT_TRUE(Chessboard({9, 6, 1.0}).validate().ok());
    EXPECT_FALSE(Chessboard({7, 7, 1.0}).validate().ok()); // 90 degree ambiguity
    EXPECT_FALSE(Chessboard({2, 5, 1.0}).validate().ok());
    EXPECT_FALSE(Chessboard({9, 6, 0.0}).validate().ok());
    const auto s = Chessboard({7, 7, 1.0}).validate();
    EXPECT_EQ(s.error().kind, ErrorKind::BadInput);
    EXPECT_NE(s.error().message.find("7x7"), std::string::npos);
}

TEST(ErrorStats, SummarisesErrors) {
    const double e[] = {1.0, 3.0, 2.0, 4.0};
    const ErrorStats s = ErrorStats::of(e);
    EXPECT_EQ(s.count, 4);
    EXPECT_DOUBLE_EQ(s.mean, 2.5);
    EXPECT_DOUBLE_EQ(s.median, 2.5);
    EXPECT_DOUBLE_EQ(s.max, 4.0);
    EXPECT_NEAR(s.rms, std::sqrt(7.5), 1e-12);
    EXPECT_EQ(ErrorStats::of({}).count, 0);
}

} // namespace
} // namespace vl::calibration
