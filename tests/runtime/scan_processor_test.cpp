// The scan processor: one scan at a time on its own thread; a newer scan supersedes the long
// part of the running job (the recording) instead of being lost.
#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "daemon/service/scan_processor.h"
#include "tests/support/test_support.h"

namespace vl::service {
namespace {

using namespace std::chrono_literals;
using vl::test::eventually;

ScanImages scanWithId(uint32_t id) {
    ScanImages s;
    s.left.resize(2);
    s.right.resize(2);
    s.scanId = id;
    return s;
}

TEST(ScanProcessor, ANewerScanSupersedesTheRunningRecordingAndIsDecodedNext) {
    std::atomic<int> done{0};
    std::atomic<bool> firstGaveUp{false};
    std::atomic<uint32_t> lastId{0};
    ScanProcessor* self = nullptr;
    ScanProcessor p(
        [&](const ScanImages& images) -> Expected<std::string> {
            // The long work: runs until told to give up (at most 10 s).
            const auto end = std::chrono::steady_clock::now() + 10s;
            while (images.scanId == 1 && std::chrono::steady_clock::now() < end) {
                if (self->cancelled()) {
                    firstGaveUp = true;
                    break;
                }
                std::this_thread::sleep_for(1ms);
            }
            EXPECT_TRUE(images.scanId == 1 || !self->cancelled()) << "a new job starts afresh";
            return std::string("ok");
        },
        2, {16, 16});
    self = &p;
    p.onResult([&](const ScanImages& images, const Expected<std::string>&, double) {
        lastId = images.scanId;
        ++done;
    });
    ScanImages first = scanWithId(1);
    ASSERT_TRUE(p.submit(first));
    ScanImages second = scanWithId(2);
    EXPECT_FALSE(p.submit(second)) << "busy with the first";
    p.supersede();
    ASSERT_TRUE(eventually([&] { return p.submit(second); }, 5s)) << "the first job gave way";
    EXPECT_TRUE(firstGaveUp);
    EXPECT_TRUE(eventually([&] { return done == 2; }, 5s));
    EXPECT_EQ(lastId.load(), 2u);
    EXPECT_TRUE(p.finish(2s));
}

TEST(ScanProcessor, SupersedeWhileIdleDoesNotCancelTheNextJob) {
    std::atomic<bool> cancelledSeen{false};
    std::atomic<int> done{0};
    ScanProcessor* self = nullptr;
    ScanProcessor p(
        [&](const ScanImages&) -> Expected<std::string> {
            cancelledSeen = self->cancelled();
            return std::string("ok");
        },
        2, {16, 16});
    self = &p;
    p.onResult([&](const ScanImages&, const Expected<std::string>&, double) { ++done; });
    p.supersede();
    ScanImages s = scanWithId(5);
    ASSERT_TRUE(p.submit(s));
    EXPECT_TRUE(eventually([&] { return done == 1; }, 5s));
    EXPECT_FALSE(cancelledSeen);
    EXPECT_TRUE(p.finish(2s));
}

TEST(ScanProcessor, DecodingLastsFromSubmitUntilTheWorkReturnsNotThroughTheRecording) {
    // The worker asks for no new scan while one is being decoded; the recording, written in
    // the callback after the skin is published, must not hold that back.
    std::atomic<bool> release{false};
    std::atomic<bool> decodingInWork{false};
    std::atomic<bool> decodingInCallback{true};
    std::atomic<bool> releaseCallback{false};
    std::atomic<int> done{0};
    ScanProcessor* self = nullptr;
    ScanProcessor p(
        [&](const ScanImages&) -> Expected<std::string> {
            decodingInWork = self->decoding();
            while (!release)
                std::this_thread::sleep_for(1ms);
            return std::string("ok");
        },
        2, {16, 16});
    self = &p;
    p.onResult([&](const ScanImages&, const Expected<std::string>&, double) {
        decodingInCallback = self->decoding();
        while (!releaseCallback)
            std::this_thread::sleep_for(1ms);
        ++done;
    });
    EXPECT_FALSE(p.decoding()) << "idle";
    ScanImages s = scanWithId(3);
    ASSERT_TRUE(p.submit(s));
    EXPECT_TRUE(p.decoding()) << "from the moment it is handed over";
    std::this_thread::sleep_for(20ms);
    EXPECT_TRUE(p.decoding());
    release = true;
    EXPECT_TRUE(eventually([&] { return !p.decoding(); }, 5s))
        << "the skin is out; the recording runs on";
    EXPECT_EQ(done.load(), 0) << "the callback (the recording) is still running";
    ScanImages next = scanWithId(4);
    EXPECT_FALSE(p.submit(next)) << "but the processor is still busy with it";
    releaseCallback = true;
    EXPECT_TRUE(eventually([&] { return done == 1; }, 5s));
    EXPECT_TRUE(decodingInWork);
    EXPECT_FALSE(decodingInCallback);
    EXPECT_TRUE(p.finish(2s));
}

} // namespace
} // namespace vl::service
