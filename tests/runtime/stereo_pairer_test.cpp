// Pairing by timestamp: the newest pair wins, stale frames are released, counts are right.
#include <gtest/gtest.h>

#include "daemon/service/stereo_pairer.h"

namespace vl::service {
namespace {

using Ring = StereoPairer::Ring;

void push(Ring& r, int64_t ms) {
    hal::FrameSlot* s = r.tryAcquire();
    ASSERT_NE(s, nullptr);
    s->meta.timestampNs = ms * 1'000'000;
    r.commit();
}

int64_t frontMs(Ring& r) {
    return r.peek(0).meta.timestampNs / 1'000'000;
}

TEST(StereoPairer, PairsWithinTolerance) {
    Ring l(4), r(4);
    StereoPairer p(2'000'000);
    push(l, 100);
    push(r, 101);
    ASSERT_TRUE(p.next(l, r));
    EXPECT_EQ(frontMs(l), 100);
    EXPECT_EQ(frontMs(r), 101);
    p.finish(l, r);
    EXPECT_EQ(p.counters().pairs, 1u);
    EXPECT_EQ(l.available(), 0u);
}

TEST(StereoPairer, NewestPairWinsAndOlderPairsCountAsDropped) {
    Ring l(4), r(4);
    StereoPairer p(2'000'000);
    for (int64_t t : {100, 133, 166}) {
        push(l, t);
        push(r, t + 1);
    }
    ASSERT_TRUE(p.next(l, r));
    EXPECT_EQ(frontMs(l), 166);
    EXPECT_EQ(p.counters().dropped, 4u); // two older pairs, both sides
    p.finish(l, r);
}

TEST(StereoPairer, FramesWithoutPartnerAreReleasedAsUnpaired) {
    Ring l(4), r(4);
    StereoPairer p(2'000'000);
    push(l, 100); // its right frame was lost
    push(r, 133);
    EXPECT_FALSE(p.next(l, r));
    EXPECT_EQ(p.counters().unpairedLeft, 1u);
    EXPECT_EQ(l.available(), 0u);
    EXPECT_EQ(r.available(), 1u) << "the right frame may still meet its partner";
    push(l, 134);
    ASSERT_TRUE(p.next(l, r));
    EXPECT_EQ(frontMs(l), 134);
    EXPECT_EQ(frontMs(r), 133);
}

TEST(StereoPairer, WaitsWhenOneSideIsEmpty) {
    Ring l(4), r(4);
    StereoPairer p(2'000'000);
    push(l, 100);
    EXPECT_FALSE(p.next(l, r));
    EXPECT_EQ(l.available(), 1u);
    EXPECT_EQ(p.counters().unpairedLeft, 0u);
}

} // namespace
} // namespace vl::service
