// steady_overlay_test.cpp - the majority vote that holds a resting hand's projector frames steady.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "pipeline/render/steady_overlay.h"

namespace vl::render {
namespace {

const cv::Vec3b kBlue(255, 0, 0), kRed(0, 0, 255), kBlack(0, 0, 0);

// A 40x20 frame, black but for the given pixels (x, y) in `colour`.
cv::Mat frameWith(std::initializer_list<cv::Point> pixels, cv::Vec3b colour) {
    cv::Mat3b f(20, 40, kBlack);
    for (const cv::Point& p : pixels)
        f(p) = colour;
    return f;
}

cv::Vec3b at(const cv::Mat& f, cv::Point p) {
    return f.at<cv::Vec3b>(p);
}

TEST(SteadyOverlay, OneFrameIsOff) {
    SteadyOverlay steady(1);
    EXPECT_FALSE(steady.enabled());
    for (int i = 0; i < 3; ++i) {
        cv::Mat f = frameWith({{i, 3}}, kRed);
        const cv::Mat drawn = f.clone();
        steady.apply(f);
        EXPECT_EQ(cv::norm(f, drawn, cv::NORM_INF), 0.0) << "frame " << i;
    }
}

TEST(SteadyOverlay, TheFirstFramesAfterAResetAreShownAsDrawn) {
    SteadyOverlay steady(3);
    cv::Mat first = frameWith({{5, 5}}, kRed);
    steady.apply(first);
    EXPECT_EQ(at(first, {5, 5}), kRed);
    // Two frames held: the third, not yet held, counts as a vote for, so each frame's pixels
    // are shown (one vote of its own and the missing frame's reach the majority of two).
    cv::Mat second = frameWith({{6, 5}}, kBlue);
    steady.apply(second);
    EXPECT_EQ(at(second, {6, 5}), kBlue);
    EXPECT_EQ(at(second, {5, 5}), kRed) << "the first frame's pixel, missed by the second";
    EXPECT_EQ(steady.held(), 2);
}

TEST(SteadyOverlay, APixelMissedOnceStaysAndOneDrawnOnceDoesNotAppear) {
    SteadyOverlay steady(3);
    const cv::Point vein{10, 10}, blink{30, 4};
    for (int i = 0; i < 3; ++i) {
        cv::Mat f = frameWith({vein}, kBlue);
        steady.apply(f);
    }
    cv::Mat missed = frameWith({blink}, kRed); // the vein missed, a stray pixel drawn
    steady.apply(missed);
    EXPECT_EQ(at(missed, vein), kBlue) << "drawn in 2 of the last 3 frames, with its colour";
    EXPECT_EQ(at(missed, blink), kBlack) << "drawn in 1 of the last 3";
    cv::Mat again = frameWith({vein}, kRed);
    steady.apply(again);
    EXPECT_EQ(at(again, vein), kRed) << "the newest frame's colour where it draws the pixel";
    EXPECT_EQ(at(again, blink), kBlack);
    cv::Mat red = frameWith({vein}, kRed);
    steady.apply(red);
    cv::Mat missedAgain = frameWith({}, kBlue);
    steady.apply(missedAgain); // the last three: red, red, missed
    EXPECT_EQ(at(missedAgain, vein), kRed) << "the colour of the newest frame that drew it";
    cv::Mat missedTwice = frameWith({}, kBlue);
    steady.apply(missedTwice); // red, missed, missed
    EXPECT_EQ(at(missedTwice, vein), kBlack) << "missed by 2 of the last 3";
}

TEST(SteadyOverlay, AResetForgetsTheHistory) {
    SteadyOverlay steady(3);
    for (int i = 0; i < 3; ++i) {
        cv::Mat f = frameWith({{1, 1}}, kBlue);
        steady.apply(f);
    }
    steady.reset();
    EXPECT_EQ(steady.held(), 0);
    cv::Mat f = frameWith({{2, 2}}, kRed);
    steady.apply(f);
    EXPECT_EQ(at(f, {1, 1}), kBlack) << "no pixel of the frames before the reset";
    EXPECT_EQ(at(f, {2, 2}), kRed);
}

TEST(SteadyOverlay, AFrameOfAnotherSizeStartsAgainAndOtherTypesAreLeftAsDrawn) {
    SteadyOverlay steady(3);
    for (int i = 0; i < 3; ++i) {
        cv::Mat f = frameWith({{1, 1}}, kBlue);
        steady.apply(f);
    }
    cv::Mat3b larger(30, 50, kBlack);
    larger(3, 3) = kRed;
    larger(7, 49) = kBlue; // in the last, partial block of 8 pixels of its row
    steady.apply(larger);
    EXPECT_EQ(steady.held(), 1);
    EXPECT_EQ(larger(1, 1), kBlack);
    EXPECT_EQ(larger(3, 3), kRed);
    cv::Mat3b missed(30, 50, kBlack);
    steady.apply(missed);
    EXPECT_EQ(missed(7, 49), kBlue) << "filled from the history (2 held, 1 vote needed)";
    EXPECT_EQ(missed(3, 3), kRed);
    cv::Mat1b gray(20, 40, uchar(0));
    gray(4, 4) = 200;
    steady.apply(gray);
    EXPECT_EQ(gray(4, 4), 200);
    EXPECT_EQ(steady.held(), 0) << "a frame it cannot vote on ends the vote";
}

TEST(SteadyOverlay, TheFrameIsVotedOnInPlace) {
    SteadyOverlay steady(3);
    cv::Mat f = frameWith({{1, 1}}, kBlue);
    const uchar* data = f.data;
    for (int i = 0; i < 5; ++i) {
        f.setTo(cv::Scalar::all(0));
        f.at<cv::Vec3b>(1, 1 + i % 2) = kBlue;
        steady.apply(f);
        EXPECT_EQ(f.data, data);
    }
    EXPECT_EQ(steady.held(), 3);
}

} // namespace
} // namespace vl::render
