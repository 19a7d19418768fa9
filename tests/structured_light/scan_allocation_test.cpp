// A second scan of the same sizes allocates only its output: the decoders', the
// reconstructor's and the model builder's buffers are reused. Counted through operator new,
// which every std container and every cv::Mat allocation (its UMatData) goes through.
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "pipeline/structured_light/skin_scanner.h"
#include "tests/structured_light/synthetic_scan.h"
#include "tests/support/allocation_counter.h"

namespace vl::structured_light {
namespace {

// Both views of a sphere scanned by a small synthetic rig.
struct SphereScan {
    geometry::Rig rig = test::syntheticRig({400, 320});
    GrayCodeLayout layout{rig.projector->size, 2};
    std::vector<cv::Mat> left, right;

    SphereScan() {
        const auto surface = test::sphereSurface({0, 0, 380}, 90);
        test::SyntheticOptions o;
        left =
            test::renderSequence(layout, rig.left.size, test::rigMapping(rig, false, surface), o);
        o.seed = 3;
        right =
            test::renderSequence(layout, rig.right.size, test::rigMapping(rig, true, surface), o);
    }
};

TEST(SkinScanner, ASecondScanAllocatesOnlyItsModel) {
    const SphereScan sc;
    const auto& [rig, layout, left, right] = sc;
    SkinScanner scanner(rig, layout, StructuredLightParams{});
    auto first = scanner.scan(left, right);
    ASSERT_TRUE(first.ok()) << first.error().message;
    const size_t points = scanner.cloud().points.size();
    ASSERT_GT(points, 10000u);

    const uint64_t before = test::allocationCount();
    auto second = scanner.scan(left, right);
    const uint64_t during = test::allocationCount() - before;
    ASSERT_TRUE(second.ok());
    EXPECT_EQ(scanner.cloud().points.size(), points);
    // The model only: its three node grids and two tile maps (OpenCV allocates each Mat's
    // header data with new), the copy of the camera's distortion vector, and the shared_ptr
    // (make_shared: one block).
    EXPECT_LE(during, 8u) << during << " allocations in a repeated scan";

    // On two threads: besides the model, each of the two std::jthread the call starts (the
    // right view's decoding, the reconstruction's second half) allocates its state and its
    // stop state; the buffers are still reused.
    auto third = scanner.scan(left, right, 2);
    ASSERT_TRUE(third.ok()) << third.error().message;
    const uint64_t beforeParallel = test::allocationCount();
    auto fourth = scanner.scan(left, right, 2);
    const uint64_t duringParallel = test::allocationCount() - beforeParallel;
    ASSERT_TRUE(fourth.ok());
    EXPECT_EQ(scanner.cloud().points.size(), points);
    EXPECT_LE(duringParallel, 8u + 2 * 2) << duringParallel << " allocations in a two-thread scan";
}

// A prepared scanner's first scan allocates no more than a later one (its buffers exist and
// have been written: SkinScanner::prepare), and scans exactly as an unprepared one.
TEST(SkinScanner, APreparedScannersFirstScanAllocatesOnlyItsModel) {
    const SphereScan sc;
    const auto& [rig, layout, left, right] = sc;
    SkinScanner plain(rig, layout, StructuredLightParams{});
    ASSERT_TRUE(plain.scan(left, right).ok());

    SkinScanner prepared(rig, layout, StructuredLightParams{});
    prepared.prepare();
    const uint64_t before = test::allocationCount();
    auto first = prepared.scan(left, right);
    const uint64_t during = test::allocationCount() - before;
    ASSERT_TRUE(first.ok()) << first.error().message;
    EXPECT_LE(during, 8u) << during << " allocations in a prepared scanner's first scan";
    ASSERT_EQ(prepared.cloud().points.size(), plain.cloud().points.size());
    for (size_t i = 0; i < plain.cloud().points.size(); ++i)
        ASSERT_EQ(prepared.cloud().points[i], plain.cloud().points[i]) << "point " << i;
}

} // namespace
} // namespace vl::structured_light
