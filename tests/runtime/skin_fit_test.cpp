// SkinFit: the worker's verdict on whether the hand is still where its skin was scanned.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "daemon/service/skin_fit.h"

namespace vl::service {
namespace {

const cv::Size kSize(320, 256);

// A textured hand shifted right by `shift` px.
cv::Mat hand(int shift) {
    cv::Mat m(kSize, CV_8UC1);
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < kSize.width; ++x)
            m.at<uint8_t>(y, x) =
                static_cast<uint8_t>(128 + 60 * std::sin((x - shift) * 0.08) * std::cos(y * 0.06));
    return m;
}

// hand(0) turned by `deg` about the view's centre.
cv::Mat turnedHand(double deg) {
    cv::Mat m;
    const cv::Mat turn = cv::getRotationMatrix2D(cv::Point2f(160, 128), deg, 1.0);
    cv::warpAffine(hand(0), m, turn, kSize, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    return m;
}

TEST(SkinFit, NoSkinNeverFits) {
    SkinFit fit(kSize);
    fit.nirFrame(hand(0), hand(0));
    EXPECT_FALSE(fit.judge(0, hand(0)));
}

TEST(SkinFit, StillHandFitsUntilItMovesAndThenStaysStale) {
    SkinFit fit(kSize);
    fit.nirFrame(hand(0), hand(0));
    fit.scanStarted(1);
    fit.scanStarted(1); // every frame of the scan says so
    EXPECT_TRUE(fit.judge(1, hand(0)));
    EXPECT_TRUE(fit.judge(1, hand(1))) << "within kSkinMotionPx";
    EXPECT_FALSE(fit.judge(1, hand(8)));
    EXPECT_FALSE(fit.judge(1, hand(0))) << "back in place is not trusted: stale until a scan";
}

// The 2D overlay follows a hand off its scan by the shift, so it is measured on every frame, also
// once the skin is stale.
TEST(SkinFit, TheHandsShiftIsHandedOverAlsoOnceTheSkinIsStale) {
    SkinFit fit(kSize);
    fit.nirFrame(hand(0), hand(0));
    fit.scanStarted(1);
    for (const int shift : {1, 8, 12}) {
        fit.judge(1, hand(shift));
        OverlayContext context;
        fit.handOver(context);
        ASSERT_TRUE(context.handShiftPx.has_value()) << shift << " px";
        EXPECT_NEAR(context.handShiftPx->x, shift, 1.0) << shift << " px";
        EXPECT_NEAR(context.handShiftPx->y, 0.0, 1.0) << shift << " px";
    }
    EXPECT_FALSE(fit.judge(1, hand(0))) << "still stale";
}

// A hand that turned in place moved less than kSkinMotionPx at the middle of the view, but its
// skin is somewhere else: stale (the old test, on the shift alone, let it fit).
TEST(SkinFit, AHandThatTurnedInPlaceIsStale) {
    SkinFit fit(kSize);
    fit.nirFrame(hand(0), hand(0));
    fit.scanStarted(1);
    EXPECT_TRUE(fit.judge(1, hand(0)));
    EXPECT_FALSE(fit.judge(1, turnedHand(8.0)));
    EXPECT_FALSE(fit.judge(1, hand(0))) << "stale until a scan";
}

TEST(SkinFit, MotionWhileTheScanIsDecodedIsSeen) {
    // The skin of scan 1 arrives after the hand has moved: judged by the frame before the scan,
    // it does not fit (judged by its first frame after arrival, it would have).
    SkinFit fit(kSize);
    fit.nirFrame(hand(0), hand(0));
    fit.scanStarted(1);
    fit.nirFrame(hand(8), hand(8)); // NIR frames between the scan and its skin
    EXPECT_FALSE(fit.judge(1, hand(8)));
}

TEST(SkinFit, ASkinWithoutAFrameBeforeItsScanIsJudgedFromItsArrival) {
    SkinFit fit(kSize);
    fit.nirFrame(hand(4), hand(4));
    EXPECT_TRUE(fit.judge(7, hand(4)));
    EXPECT_TRUE(fit.judge(7, hand(5)));
    EXPECT_FALSE(fit.judge(7, hand(12)));
}

TEST(SkinFit, ANewScanFitsTheHandWhereItNowIs) {
    SkinFit fit(kSize);
    fit.nirFrame(hand(0), hand(0));
    fit.scanStarted(1);
    EXPECT_TRUE(fit.judge(1, hand(0)));
    fit.nirFrame(hand(10), hand(10));
    EXPECT_FALSE(fit.judge(1, hand(10)));
    fit.scanStarted(2);
    fit.nirFrame(hand(10), hand(10));
    EXPECT_TRUE(fit.judge(2, hand(10)));
    EXPECT_FALSE(fit.judge(2, hand(20)));
}

// With keepPairs the pair of the frame before the scan is kept for the 3D pipeline: the hand
// where the skin was scanned, however far it has moved since.
TEST(SkinFit, KeepsThePairTheSkinWasScannedAt) {
    SkinFit fit(kSize, true);
    fit.nirFrame(hand(0), hand(2));
    fit.scanStarted(1);
    fit.nirFrame(hand(8), hand(10)); // the hand moves while the scan is decoded
    EXPECT_EQ(fit.scanPair(), nullptr) << "no skin judged yet";
    EXPECT_FALSE(fit.judge(1, hand(8)));
    const NirPair* pair = fit.scanPair();
    ASSERT_NE(pair, nullptr);
    EXPECT_EQ(cv::norm(pair->left, hand(0), cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(pair->right, hand(2), cv::NORM_INF), 0.0);
    fit.nirFrame(hand(12), hand(14));
    EXPECT_FALSE(fit.judge(1, hand(12)));
    EXPECT_EQ(cv::norm(fit.scanPair()->left, hand(0), cv::NORM_INF), 0.0) << "kept until the next";
    fit.scanStarted(2);
    fit.nirFrame(hand(12), hand(14));
    EXPECT_TRUE(fit.judge(2, hand(12)));
    EXPECT_EQ(cv::norm(fit.scanPair()->left, hand(12), cv::NORM_INF), 0.0);
}

TEST(SkinFit, KeepsNoPairUnlessAskedOrWithoutAFrameBeforeTheScan) {
    SkinFit plain(kSize);
    plain.nirFrame(hand(0), hand(0));
    plain.scanStarted(1);
    EXPECT_TRUE(plain.judge(1, hand(0)));
    EXPECT_EQ(plain.scanPair(), nullptr);

    SkinFit fit(kSize, true);
    fit.nirFrame(hand(4), hand(4));
    EXPECT_TRUE(fit.judge(7, hand(4))) << "judged from its arrival";
    EXPECT_EQ(fit.scanPair(), nullptr);
}

} // namespace
} // namespace vl::service
