// segmentation_bench.cpp - how long the vein segmentation of one NIR frame takes, per stage.
//
// The frame is the left view of a simulated hand capture (hal/sim, seed 1, 1280x1024),
// rendered once into a temporary directory. OpenCV is held to one thread, as the segmenter
// itself is single-threaded: the budget is one core per view.
//   BM_Segment/realtime      the device path (downsample 4, hand mask, graph + mask output)
//   BM_Segment/graph_only    the same without the input-resolution mask
//   BM_Segment/realtime_shaded  the device path once the skin is scanned: the frame divided
//                            by the scan's shading map first (skin_shading.h; the capture is
//                            rendered with its Gray codes and scanned once, before timing)
//   BM_Segment/full          the full-resolution path (downsample 1), for reference
//   BM_Gmf                   the matched-filter baseline at the working resolution
//   BM_VesselClassifier      the supervised classifier's step (vessel_classifier.h) on an
//                            image of DRIVE's size (565x584, the frame's centre, a disc FOV):
//                            its features and the network over the FOV, with a network of
//                            the shipped model's shape (26-32-32-1); the offline path of
//                            `veinlight segment --config config/drive.toml`
// Counters: per-stage milliseconds (wall clock, mean over the iterations).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hal/sim/capture_renderer.h"
#include "pipeline/segmentation/gaussian_matched_filter.h"
#include "pipeline/segmentation/pixel_features.h"
#include "pipeline/segmentation/segmenter.h"
#include "pipeline/segmentation/vessel_classifier.h"
#include "tests/segmentation/scan_shading.h"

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

// The same frame's skin-scan shading map (left view), from the capture rendered with its Gray
// codes and scanned as the device does (tests/segmentation/scan_shading.h); empty when
// anything fails (said on stderr).
const cv::Mat1f& shadingMap() {
    static const cv::Mat1f map = [] {
        const fs::path dir =
            fs::temp_directory_path() / ("veinlight-seg-bench-scan-" + std::to_string(::getpid()));
        vl::sim::CaptureSpec spec;
        spec.seed = 1;
        spec.writeGroundTruth = false;
        cv::Mat1f out;
        if (auto s = vl::sim::renderCapture(spec, dir); !s)
            std::fprintf(stderr, "simulator: %s\n", s.error().message.c_str());
        else if (auto maps = vl::segmentation::eval::shadingFromScan(dir); !maps)
            std::fprintf(stderr, "no shading map from the skin scan: %s\n",
                         maps.error().message.c_str());
        else
            out = (*maps)[0];
        std::error_code ec;
        fs::remove_all(dir, ec);
        return out;
    }();
    return map;
}

// One thread for OpenCV too (the targets are per core) and the frame, or nullptr after
// skipping the benchmark with the reason.
const cv::Mat* oneThreadFrame(benchmark::State& state) {
    cv::setNumThreads(1);
    const cv::Mat& img = frame();
    if (img.empty()) {
        state.SkipWithError("no simulated frame");
        return nullptr;
    }
    return &img;
}

void runSegment(benchmark::State& state, SegmentationParams params, SegmentationOutputs what,
                bool shaded = false) {
    const cv::Mat* input = oneThreadFrame(state);
    if (!input)
        return;
    const cv::Mat& img = *input;
    Segmenter seg(params);
    if (shaded) {
        if (shadingMap().empty()) {
            state.SkipWithError("no shading map");
            return;
        }
        seg.setShading(shadingMap());
    }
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
void BM_Segment_realtime_shaded(benchmark::State& state) {
    runSegment(state, {}, {true, false}, true);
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
    const cv::Mat* input = oneThreadFrame(state);
    if (!input)
        return;
    const cv::Mat& img = *input;
    GaussianMatchedFilter gmf;
    GmfResult r;
    const SegmentationParams p;
    for (auto _ : state)
        benchmark::DoNotOptimize(gmf.run(img, cv::Mat(), p, r).ok());
}

void BM_VesselClassifier(benchmark::State& state) {
    const cv::Mat* input = oneThreadFrame(state);
    if (!input)
        return;
    const cv::Mat& img = *input;
    const cv::Size size(565, 584);
    const cv::Mat image = img(cv::Rect((img.cols - size.width) / 2, (img.rows - size.height) / 2,
                                       size.width, size.height))
                              .clone();
    cv::Mat1b fov = cv::Mat1b::zeros(size);
    cv::circle(fov, {size.width / 2, size.height / 2}, 270, 255, cv::FILLED);
    SegmentationParams p;
    p.downsample = 1;
    p.hand.enabled = false;
    Segmenter seg(p);
    SegmentationResult ias;
    if (!seg.run(image, fov, ias, {true, true})) {
        state.SkipWithError("segmentation failed");
        return;
    }
    const auto k = static_cast<Eigen::Index>(PixelFeatures::names().size());
    auto net = Mlp::fromLayers({{Eigen::MatrixXf::Random(32, k), Eigen::VectorXf::Random(32)},
                                {Eigen::MatrixXf::Random(32, 32), Eigen::VectorXf::Random(32)},
                                {Eigen::MatrixXf::Random(1, 32), Eigen::VectorXf::Random(1)}});
    auto classifier = VesselClassifier::create({PixelFeatures::names(), *net, 0.5F, {}});
    if (!classifier) {
        state.SkipWithError(classifier.error().message.c_str());
        return;
    }
    std::vector<cv::Mat1f> maps;
    cv::Mat1f probability;
    cv::Mat1b mask;
    double featuresMs = 0, classifyMs = 0;
    using Clock = std::chrono::steady_clock;
    const auto ms = [](Clock::time_point a, Clock::time_point b) {
        return std::chrono::duration<double, std::milli>(b - a).count();
    };
    for (auto _ : state) {
        const auto t0 = Clock::now();
        if (!PixelFeatures::compute(image, fov, ias.vesselness, ias.mask, true, maps)) {
            state.SkipWithError("features failed");
            return;
        }
        const auto t1 = Clock::now();
        if (!classifier->classify(maps, fov, probability, mask)) {
            state.SkipWithError("classify failed");
            return;
        }
        featuresMs += ms(t0, t1);
        classifyMs += ms(t1, Clock::now());
        benchmark::DoNotOptimize(mask.data);
    }
    const double n = static_cast<double>(state.iterations());
    state.counters["features_ms"] = featuresMs / n;
    state.counters["network_ms"] = classifyMs / n;
}

BENCHMARK(BM_Segment_realtime)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Segment_realtime_shaded)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Segment_graph_only)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Segment_full)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Gmf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VesselClassifier)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
