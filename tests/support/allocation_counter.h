// allocation_counter.h - counts the calls of the global operator new in a test binary that
// links the `veinlight_allocation_counter` object library, which replaces the operator (so
// such a test needs a binary of its own). For "no allocation per frame": read the count
// before and after the steady-state frames.
#pragma once

#include <cstdint>

namespace vl::test {

// operator new calls (every form: plain, array, nothrow, aligned) since the binary started,
// on all threads.
[[nodiscard]] uint64_t allocationCount();

} // namespace vl::test
