// No heap allocation per frame in steady state: this binary replaces the global operator new
// (and, outside sanitizer builds, malloc and its relatives, which cv::Mat uses through
// cv::fastMalloc) with counting versions, and runs the segmenter over many different frames.
// Only allocations made on the test thread while counting is on are counted.
#include <cstdlib>
#include <execinfo.h>
#include <new>

#include <gtest/gtest.h>

#include "pipeline/segmentation/segmenter.h"
#include "tests/segmentation/synthetic_images.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define VL_COUNT_MALLOC 0 // the sanitizers own malloc
#else
#define VL_COUNT_MALLOC 1
#endif

namespace {

thread_local bool tCounting = false;
thread_local long tAllocations = 0;

inline void note() {
    if (tCounting) {
        ++tAllocations;
        if (tAllocations == 1 && std::getenv("VL_ALLOC_TRACE")) {
            tCounting = false;
            void* bt[32];
            const int n = backtrace(bt, 32);
            backtrace_symbols_fd(bt, n, 2);
            tCounting = true;
        }
    }
}

} // namespace

void* operator new(std::size_t n) {
    note();
    if (void* p = std::malloc(n ? n : 1))
        return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
    return operator new(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
    note();
    return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
    return operator new(n, t);
}
void* operator new(std::size_t n, std::align_val_t a) {
    note();
    void* p = nullptr;
    if (posix_memalign(&p, std::max(sizeof(void*), static_cast<std::size_t>(a)), n ? n : 1) != 0)
        throw std::bad_alloc();
    return p;
}
void* operator new[](std::size_t n, std::align_val_t a) {
    return operator new(n, a);
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete[](void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
    std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
    std::free(p);
}

#if VL_COUNT_MALLOC
// glibc lets a program replace malloc; these forward to its implementation.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
    note();
    return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
    note();
    return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
    note();
    return __libc_realloc(p, n);
}
void free(void* p) {
    __libc_free(p);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
    note();
    void* p = __libc_memalign(align, n);
    if (!p)
        return ENOMEM;
    *out = p;
    return 0;
}
void* aligned_alloc(std::size_t align, std::size_t n) {
    note();
    return __libc_memalign(align, n);
}
void* memalign(std::size_t align, std::size_t n) {
    note();
    return __libc_memalign(align, n);
}
}
#endif

namespace vl::segmentation {
namespace {

// A lit hand with veins at 1280x1024 that moves a little and has new noise in every frame,
// so that the hand's box, the skeleton and the graph differ from frame to frame.
synthetic::Rendered handFrame(int i) {
    synthetic::Scene s;
    s.size = {1280, 1024};
    s.seed = static_cast<uint64_t>(100 + i);
    s.noise = 0.01f;
    s.blurSigma = 3.f;
    const float dx = 25.f * std::sin(0.7f * static_cast<float>(i));
    const float dy = 15.f * std::cos(0.5f * static_cast<float>(i));
    s.handCentre = {640.f + dx, 520.f + dy};
    s.handAxes = {900.f + 10.f * static_cast<float>(i % 3), 620.f};
    std::vector<synthetic::Vessel> v(4);
    v[0].polyline = {
        {300 + dx, 560 + dy}, {520 + dx, 500 + dy}, {760 + dx, 470 + dy}, {980 + dx, 420 + dy}};
    v[1].polyline = {{520 + dx, 500 + dy}, {700 + dx, 640 + dy}, {900 + dx, 700 + dy}};
    v[2].polyline = {{420 + dx, 360 + dy}, {640 + dx, 420 + dy}, {760 + dx, 470 + dy}};
    v[3].polyline = {{350 + dx, 700 + dy}, {600 + dx, 760 + dy - static_cast<float>(i)}};
    const float widths[4] = {24, 18, 16, 14};
    for (size_t k = 0; k < v.size(); ++k) {
        v[k].width = widths[k];
        v[k].contrast = 0.12f;
    }
    return synthetic::render(s, v);
}

TEST(SegmenterAllocation, NoHeapAllocationPerFrameInSteadyState) {
#if !VL_COUNT_MALLOC
    GTEST_SKIP() << "malloc is owned by the sanitizer in this build";
#endif
    constexpr int kFrames = 12;
    std::vector<cv::Mat1b> frames;
    for (int i = 0; i < kFrames; ++i)
        frames.push_back(handFrame(i).image);
    // A skin scan's shading map (skin_shading.h), as the 3D path sets it: a gentle ramp.
    cv::Mat1f shading(frames[0].size());
    for (int y = 0; y < shading.rows; ++y)
        for (int x = 0; x < shading.cols; ++x)
            shading(y, x) = 0.8f + 0.4f * static_cast<float>(x) / static_cast<float>(shading.cols);
    for (const bool shaded : {false, true})
        for (const SegmentationOutputs what : {SegmentationOutputs{true, false}, {true, true}}) {
            Segmenter seg; // device defaults: hand mask, downsample 4
            if (shaded)
                seg.setShading(shading);
            SegmentationResult out;
            // The first frame of a size sizes every buffer; after it, nothing may be allocated,
            // including on frames never seen before.
            ASSERT_TRUE(seg.run(frames[0], cv::Mat(), out, what).ok());
            size_t branches = 0;
            long allocations = 0;
            for (int pass = 0; pass < 2; ++pass)
                for (int i = 1; i < kFrames; ++i) {
                    tAllocations = 0;
                    tCounting = true;
                    const Status s = seg.run(frames[static_cast<size_t>(i)], cv::Mat(), out, what);
                    tCounting = false;
                    ASSERT_TRUE(s.ok());
                    allocations += tAllocations;
                    EXPECT_EQ(tAllocations, 0) << "frame " << i << " pass " << pass;
                    branches += out.graph.branches.size();
                }
            EXPECT_EQ(allocations, 0);
            EXPECT_GT(branches, 2u * (kFrames - 1)); // the frames did have veins to trace
        }
}

TEST(SegmenterAllocation, CountingWorks) {
    // The counter itself: a vector growth and a cv::Mat are seen.
    tAllocations = 0;
    tCounting = true;
    {
        std::vector<int> v(1000);
        cv::Mat1f m(64, 64);
        (void)v;
        (void)m;
    }
    tCounting = false;
    EXPECT_GE(tAllocations, VL_COUNT_MALLOC ? 2 : 1);
}

} // namespace
} // namespace vl::segmentation
