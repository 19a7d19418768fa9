// AtomicRequest groups properties by object and refuses what it cannot hold.
#include <gtest/gtest.h>

#include "hal/drm/atomic_request.h"

namespace vl::hal {
namespace {

TEST(AtomicRequest, HoldsAModesetAndRefusesMore) {
    AtomicRequest r;
    // A modeset: connector 1 prop, CRTC 2, plane 10.
    EXPECT_TRUE(r.add(40, 1, 31));
    EXPECT_TRUE(r.add(31, 2, 99));
    EXPECT_TRUE(r.add(31, 3, 1));
    for (uint32_t p = 0; p < 10; ++p)
        EXPECT_TRUE(r.add(35, 10 + p, p));
    for (uint32_t p = 13; p < 32; ++p)
        EXPECT_TRUE(r.add(35, 10 + p, p));
    EXPECT_FALSE(r.add(35, 99, 0)) << "32 properties at most";
    r.clear();
    for (uint32_t o = 0; o < 8; ++o)
        EXPECT_TRUE(r.add(100 + o, 1, 0));
    EXPECT_FALSE(r.add(200, 1, 0)) << "8 objects at most";
    // No card: the ioctl's error comes back. (qemu-user, which runs the aarch64 build of this
    // test, does not pass DRM ioctls through and answers ENOSYS before looking at the fd.)
    const int rc = r.commit(-1, 0, nullptr);
    EXPECT_TRUE(rc == -EBADF || rc == -ENOSYS) << "commit returned " << rc;
}

} // namespace
} // namespace vl::hal
