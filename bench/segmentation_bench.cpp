// segmentation_bench.cpp - how long the vein segmentation of one NIR frame takes, per stage.
//
// The frame is the left view of a simulated hand capture (hal/sim, seed 1, 1280x1024),
// rendered once into a temporary directory. OpenCV is held to one thread, as the segmenter
// itself is single-threaded: the budget is one core per view.
//   BM_Segment/realtime      the device path (downsample 4, hand mask, graph + mask output)
//   BM_Segment/graph_only    the same without the input-resolution mask
//   BM_Segment/full          the full-resolution path (downsample 1), for reference
//   BM_Gmf                   the matched-filter baseline at the working resolution
// Counters: per-stage milliseconds (wall clock, mean over the iterations).
#include <cstdio>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hal/sim/capture_renderer.h"
#include "pipeline/segmentation/gaussian_matched_filter.h"
#include "pipeline/segmentation/segmenter.h"

namespace {

namespace fs = std::filesystem;
using namespace vl::segmentation;

const cv::Mat& frame() {
    static const cv::Mat image = [] {
        const fs::path dir =
            fs::temp_directory_path() / ("veinlight-seg-bench-" + std::to_string(::getpid()));
        vl::sim::CaptureSpec spec;
        spec.seed = 1;
        spec.writeGray = false;
        spec.writeGroundTruth = false;
        cv::Mat img;
        if (auto s = vl::sim::renderCapture(spec, dir); s)
            img = cv::imread((dir / "nir" / "left_0000.png").string(), cv::IMREAD_GRAYSCALE);
        else
            std::fprintf(stderr, "simulator: %s\n", s.error().message.c_str());
        std::error_code ec;
        fs::remove_all(dir, ec);
        return img;
    }();
    return image;
}

void runSegment(benchmark::State& state, SegmentationParams params, SegmentationOutputs what) {
    cv::setNumThreads(1);
    const cv::Mat& img = frame();
    if (img.empty()) {
        state.SkipWithError("no simulated frame");
        return;
    }
    Segmenter seg(params);
    SegmentationResult r;
    for (int i = 0; i < 3; ++i) // warm-up: buffers sized, centroids settled
        (void)seg.run(img, cv::Mat(), r, what);
    std::array<double, static_cast<size_t>(Stage::kCount)> sum{};
    for (auto _ : state) {
        if (!seg.run(img, cv::Mat(), r, what)) {
            state.SkipWithError("segmentation failed");
            return;
        }
        for (size_t k = 0; k < sum.size(); ++k)
            sum[k] += r.timing.ms[k];
        benchmark::DoNotOptimize(r.graph.points.data());
    }
    const double n = static_cast<double>(state.iterations());
    for (size_t k = 0; k < sum.size(); ++k)
        state.counters[std::string(stageName(static_cast<Stage>(k))) + "_ms"] = sum[k] / n;
    state.counters["branches"] = static_cast<double>(r.graph.branches.size());
}

void BM_Segment_realtime(benchmark::State& state) {
    runSegment(state, {}, {true, false});
}
void BM_Segment_graph_only(benchmark::State& state) {
    runSegment(state, {}, {false, false});
}
void BM_Segment_full(benchmark::State& state) {
    SegmentationParams p;
    p.downsample = 1;
    runSegment(state, p, {true, false});
}

void BM_Gmf(benchmark::State& state) {
    cv::setNumThreads(1);
    const cv::Mat& img = frame();
    if (img.empty()) {
        state.SkipWithError("no simulated frame");
        return;
    }
    GaussianMatchedFilter gmf;
    GmfResult r;
    const SegmentationParams p;
    for (auto _ : state)
        benchmark::DoNotOptimize(gmf.run(img, cv::Mat(), p, r).ok());
}

BENCHMARK(BM_Segment_realtime)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Segment_graph_only)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Segment_full)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Gmf)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
