// TriggerHistory: a frame is tagged with the newest trigger before its exposure started.
#include <gtest/gtest.h>

#include "hal/core/trigger_history.h"

namespace vl::hal {
namespace {

TEST(TriggerHistory, NewestTriggerBeforeTheFrame) {
    TriggerHistory h;
    EXPECT_EQ(h.tagFor(1000), 0u) << "no trigger yet";
    h.note(11, 1000);
    h.note(12, 2000);
    h.note(13, 3000);
    EXPECT_EQ(h.tagFor(999), 0u) << "older than every trigger";
    EXPECT_EQ(h.tagFor(1000), 11u);
    EXPECT_EQ(h.tagFor(2500), 12u);
    EXPECT_EQ(h.tagFor(9000), 13u);
}

TEST(TriggerHistory, RemembersTheLastSixteen) {
    TriggerHistory h;
    for (uint64_t i = 1; i <= 40; ++i)
        h.note(i, static_cast<int64_t>(i) * 100);
    EXPECT_EQ(h.tagFor(4000), 40u);
    EXPECT_EQ(h.tagFor(2550), 25u);
    EXPECT_EQ(h.tagFor(2400), 0u) << "forgotten";
    h.clear();
    EXPECT_EQ(h.tagFor(4000), 0u);
}

} // namespace
} // namespace vl::hal
