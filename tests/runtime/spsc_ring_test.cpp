// The SPSC ring: semantics on one thread, and a two-thread stress test (run under TSan in CI).
#include <thread>

#include <gtest/gtest.h>

#include "daemon/service/spsc_ring.h"

namespace vl::service {
namespace {

struct Item {
    uint64_t value = 0;
    uint64_t check = 0;
    int initialised = 0;
};

TEST(SpscRing, SlotsArePreallocatedOnceAndReused) {
    int inits = 0;
    SpscRing<Item> ring(3, [&](Item& i) {
        i.initialised = 1;
        ++inits;
    });
    EXPECT_EQ(inits, 3);
    for (int round = 0; round < 10; ++round) {
        Item* a = ring.tryAcquire();
        ASSERT_NE(a, nullptr);
        EXPECT_EQ(a->initialised, 1);
        a->value = static_cast<uint64_t>(round);
        ring.commit();
        ASSERT_EQ(ring.available(), 1u);
        EXPECT_EQ(ring.peek(0).value, static_cast<uint64_t>(round));
        ring.release();
    }
}

TEST(SpscRing, FullAndEmpty) {
    SpscRing<Item> ring(2);
    EXPECT_EQ(ring.available(), 0u);
    ASSERT_NE(ring.tryAcquire(), nullptr);
    ring.commit();
    ASSERT_NE(ring.tryAcquire(), nullptr);
    ring.commit();
    EXPECT_EQ(ring.tryAcquire(), nullptr) << "both slots published, none released";
    EXPECT_EQ(ring.available(), 2u);
    ring.release(1);
    EXPECT_NE(ring.tryAcquire(), nullptr);
}

TEST(SpscRing, ConsumerSeesEveryPublishedSlotInOrder) {
    SpscRing<Item> ring(4);
    for (uint64_t v = 1; v <= 3; ++v) {
        Item* slot = ring.tryAcquire();
        ASSERT_NE(slot, nullptr);
        slot->value = v;
        ring.commit();
    }
    ASSERT_EQ(ring.available(), 3u);
    EXPECT_EQ(ring.peek(0).value, 1u);
    EXPECT_EQ(ring.peek(2).value, 3u);
    ring.release(2); // skip to the newest
    ASSERT_EQ(ring.available(), 1u);
    EXPECT_EQ(ring.peek(0).value, 3u);
}

// Two threads, a million items through a small ring: every item arrives once, in order, with
// the contents written before its publication (the check field would tear otherwise).
TEST(SpscRing, TwoThreadStress) {
    constexpr uint64_t kItems = 1'000'000;
    SpscRing<Item> ring(8);
    std::thread producer([&] {
        for (uint64_t v = 1; v <= kItems;) {
            Item* slot = ring.tryAcquire();
            if (!slot) {
                std::this_thread::yield();
                continue;
            }
            slot->value = v;
            slot->check = v * 2654435761u;
            ring.commit();
            ++v;
        }
    });
    uint64_t expected = 1, sum = 0;
    while (expected <= kItems) {
        const size_t n = ring.available();
        if (n == 0) {
            std::this_thread::yield();
            continue;
        }
        for (size_t k = 0; k < n; ++k) {
            const Item& it = ring.peek(k);
            ASSERT_EQ(it.value, expected);
            ASSERT_EQ(it.check, it.value * 2654435761u);
            sum += it.value;
            ++expected;
        }
        ring.release(n);
    }
    producer.join();
    EXPECT_EQ(sum, kItems * (kItems + 1) / 2);
}

} // namespace
} // namespace vl::service
