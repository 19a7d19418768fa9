// SegmentationThread: the same result as segmenting on the caller's thread, frame after frame,
// threaded or not; errors come back as the frame's Status; destruction with a frame in flight
// is clean. Part of runtime_test, so it also runs under TSan and ASan.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "daemon/service/segmentation_thread.h"

namespace vl::service {
namespace {

// A lit "hand" with two dark veins, 320x256.
cv::Mat handImage(int shift) {
    cv::Mat img(256, 320, CV_8UC1, cv::Scalar(10));
    cv::ellipse(img, {160, 128}, {130, 100}, 0, 0, 360, cv::Scalar(190), cv::FILLED);
    cv::line(img, {60 + shift, 90}, {260 + shift, 150}, cv::Scalar(150), 5);
    cv::line(img, {120, 200}, {200 + shift, 60}, cv::Scalar(160), 4);
    cv::GaussianBlur(img, img, {0, 0}, 2.0);
    return img;
}

segmentation::SegmentationParams smallParams() {
    segmentation::SegmentationParams p;
    p.downsample = 1;
    p.hand.fingerWidthPx = 0;
    p.hand.fingerRootMarginPx = 0;
    p.hessian.sigmaMinPx = 1.5;
    p.hessian.sigmaMaxPx = 3.0;
    return p;
}

TEST(SegmentationThread, SameResultAsTheCallersThreadFrameAfterFrame) {
    const auto params = smallParams();
    SegmentationThread thread(params);
    segmentation::Segmenter direct(params);
    segmentation::SegmentationResult want;
    for (int frame = 0; frame < 5; ++frame) {
        const cv::Mat img = handImage(3 * frame);
        thread.start(img);
        ASSERT_TRUE(direct.run(img, cv::Mat(), want).ok());
        const Status s = thread.wait();
        ASSERT_TRUE(s.ok()) << s.error().message;
        const auto& got = thread.result();
        EXPECT_EQ(cv::norm(got.mask, want.mask, cv::NORM_INF), 0) << "frame " << frame;
        EXPECT_EQ(got.graph.points.size(), want.graph.points.size()) << "frame " << frame;
        EXPECT_FALSE(got.graph.branches.empty()) << "frame " << frame;
    }
}

TEST(SegmentationThread, UnthreadedSegmentsInWaitAndGraphOnlyHasNoMask) {
    const auto params = smallParams();
    SegmentationThread inline_(params, segmentation::SegmentationOutputs{.mask = false}, false);
    segmentation::Segmenter direct(params);
    segmentation::SegmentationResult want;
    for (int frame = 0; frame < 3; ++frame) {
        const cv::Mat img = handImage(4 * frame);
        inline_.start(img);
        ASSERT_TRUE(direct.run(img, cv::Mat(), want).ok());
        const Status s = inline_.wait();
        ASSERT_TRUE(s.ok()) << s.error().message;
        const auto& got = inline_.result();
        EXPECT_TRUE(got.mask.empty()) << "the mask was not asked for";
        ASSERT_EQ(got.graph.points.size(), want.graph.points.size()) << "frame " << frame;
        for (size_t i = 0; i < want.graph.points.size(); ++i)
            ASSERT_EQ(got.graph.points[i].position, want.graph.points[i].position);
    }
    const cv::Mat empty;
    inline_.start(empty);
    EXPECT_FALSE(inline_.wait().ok());
    EXPECT_FALSE(inline_.wait().ok()) << "a wait() without start() is refused";
}

TEST(SegmentationThread, BadInputComesBackAsTheFramesStatus) {
    SegmentationThread thread(smallParams());
    const cv::Mat empty;
    thread.start(empty);
    const Status s = thread.wait();
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("empty"), std::string::npos) << s.error().message;
    // ... and the thread goes on.
    const cv::Mat img = handImage(0);
    thread.start(img);
    EXPECT_TRUE(thread.wait().ok());
    EXPECT_FALSE(thread.wait().ok()) << "a wait() without start() is refused";
}

TEST(SegmentationThread, AbandonWaitsForTheFrameOrDropsItInline) {
    for (const bool threaded : {true, false}) {
        SegmentationThread thread(smallParams(), {}, threaded);
        cv::Mat img = handImage(0);
        thread.start(img);
        thread.abandon(); // the image may go now
        img.release();
        thread.abandon(); // nothing started: a no-op
        EXPECT_FALSE(thread.wait().ok()) << "abandoned: nothing to wait for";
        const cv::Mat next = handImage(2);
        thread.start(next);
        EXPECT_TRUE(thread.wait().ok()) << (threaded ? "threaded" : "inline");
    }
}

TEST(SegmentationThread, DestroyedWithAFrameInFlight) {
    const cv::Mat img = handImage(0);
    {
        SegmentationThread thread(smallParams());
        thread.start(img);
    } // joins after the frame
    SUCCEED();
}

} // namespace
} // namespace vl::service
