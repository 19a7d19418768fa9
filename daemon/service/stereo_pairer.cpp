// stereo_pairer.cpp
#include "daemon/service/stereo_pairer.h"

namespace vl::service {

namespace {
int64_t stamp(StereoPairer::Ring& r, size_t k) {
    return r.peek(k).meta.timestampNs;
}
} // namespace

bool StereoPairer::next(Ring& left, Ring& right) {
    const size_t nl = left.available();
    const size_t nr = right.available();
    if (nl == 0 || nr == 0)
        return false;

    // The newest pair: scan left from newest to oldest, right likewise (timestamps increase
    // along each ring, and the rings hold a handful of slots, so a double loop is cheapest).
    for (size_t i = nl; i-- > 0;) {
        for (size_t j = nr; j-- > 0;) {
            if (!matches(stamp(left, i), stamp(right, j)))
                continue;
            // Older frames: dropped if they had a partner (a newer pair won), else unpaired.
            for (size_t a = 0; a < i; ++a) {
                bool partner = false;
                for (size_t b = 0; b < nr && !partner; ++b)
                    partner = matches(stamp(left, a), stamp(right, b));
                ++(partner ? counters_.dropped : counters_.unpairedLeft);
            }
            for (size_t b = 0; b < j; ++b) {
                bool partner = false;
                for (size_t a = 0; a < nl && !partner; ++a)
                    partner = matches(stamp(left, a), stamp(right, b));
                ++(partner ? counters_.dropped : counters_.unpairedRight);
            }
            left.release(i);
            right.release(j);
            ++counters_.pairs;
            return true;
        }
    }

    // No pair. Frames older than the other side's newest by more than the tolerance can never
    // pair (the other camera's future frames are newer still): release them.
    const int64_t newestLeft = stamp(left, nl - 1);
    const int64_t newestRight = stamp(right, nr - 1);
    size_t staleLeft = 0;
    while (staleLeft < nl && stamp(left, staleLeft) < newestRight - toleranceNs_)
        ++staleLeft;
    size_t staleRight = 0;
    while (staleRight < nr && stamp(right, staleRight) < newestLeft - toleranceNs_)
        ++staleRight;
    left.release(staleLeft);
    right.release(staleRight);
    counters_.unpairedLeft += staleLeft;
    counters_.unpairedRight += staleRight;
    return false;
}

void StereoPairer::finish(Ring& left, Ring& right) {
    left.release(1);
    right.release(1);
}

} // namespace vl::service
