// stereo_bench.cpp - how long one stereo frame of 3D veins takes, per stage and whole.
//
// The pair is the first NIR frame of a simulated hand capture (hal/sim, seed 1, 1280x1024,
// 1280x720 projector), rendered once with its Gray-code set into a temporary directory that is
// removed after loading. The skin model is scanned from the Gray codes once, before any timing:
// the device scans in an idle window, not per frame; its shading maps (skin_shading.h) are
// divided out of both views' frames, as the daemon does once the skin is scanned. OpenCV is
// held to one thread; the budget is per core.
//   BM_SegmentBothViews        both views, left then right, as the daemon's stereo overlay
//                              segments them on one core (graph-only)
//   BM_Reconstruct             VeinReconstructor::reconstruct on the two centreline graphs:
//                              matching, triangulation, fitting, depth below the skin
//                              (target <= 10 ms); /tracker_seed:1 also hands it the NIR
//                              frames, as the per-frame loop of vein_reconstructor.h does to
//                              be able to track the next frames, so the tracker is started
//                              (`veinlight process` passes none: /tracker_seed:0)
//   BM_Render                  the reconstructed veins drawn into projector pixels
//   BM_SteadyOverlay           the majority vote over a resting hand's last three projector
//                              frames (render/steady_overlay.h), a third of the veins
//                              missing from each frame in turn
//   BM_Frame_OneThread         both segmentations + reconstruction + render, one thread
//                              (target <= 40 ms); /tracker_seed as above
//   BM_Frame_TwoThreads        the same with the right view segmented on a second thread while
//                              the left is segmented on this one (target <= 25 ms), through the
//                              daemon's own SegmentationThread (daemon/service).
//   BM_GlobalMotion            the worker's global shift of the left view against a reference
//                              (tracking/global_motion.h), the scene moved 8 and 60 px;
//                              /levels:1 one level from zero in 4 steps (before stop 38),
//                              /levels:2 the default (half resolution first)
//   BM_TrackedFrame            a frame the tracker follows off the skin scan (LK on the pairs
//                              in both views, the rigid motion, the veins drawn), the scene
//                              shifted 2 and 5 px in turn; counters split tracking / rendering
//   BM_Fallback2d              the 2D overlay the worker draws while the hand moves (no 3D):
//                              the left view segmented (graph only) and its centreline band
//                              warped into the projector through the working-distance plane
//                              (PlaneOverlayPipeline::process); counters split it.
//                              /tiled:0 remaps the whole projector frame, as before the tiles;
//                              /band:0 draws the full-resolution mask, as before stop 33.
// The segmentation is the daemon's: both views graph-only (the 2D fallback renders the left
// mask when it draws).
// All timings are wall clock (UseRealTime): the two-thread case has work off the main thread.
// Counters: per-stage milliseconds, means over the iterations (from the stages' own timing
// reports where they have one).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "daemon/service/plane_overlay_pipeline.h"
#include "daemon/service/segmentation_thread.h"
#include "hal/io/capture_dir.h"
#include "hal/sim/capture_renderer.h"
#include "pipeline/render/plane_warp.h"
#include "pipeline/render/steady_overlay.h"
#include "pipeline/render/vein_projection.h"
#include "pipeline/segmentation/segmenter.h"
#include "pipeline/stereo/vein_reconstructor.h"
#include "pipeline/structured_light/skin_scanner.h"
#include "pipeline/structured_light/skin_shading.h"
#include "pipeline/tracking/global_motion.h"

namespace {

namespace fs = std::filesystem;
namespace seg = vl::segmentation;
namespace st = vl::stereo;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

struct Scene {
    vl::geometry::Rig rig;
    cv::Mat left, right; // the first NIR pair, CV_8UC1
    std::shared_ptr<const vl::structured_light::SkinModel> skin;
    double scanMs = 0; // the skin scan, once (not per frame)
};

std::optional<Scene> loadScene(const fs::path& dir) {
    auto capture = vl::io::openCapture(dir);
    if (!capture || capture->nirFrames.empty() || !capture->gray) {
        std::fprintf(stderr, "simulated capture: %s\n",
                     capture ? "no NIR frame or Gray set" : capture.error().message.c_str());
        return std::nullopt;
    }
    auto rig = capture->calib.rig((dir / "calib.yaml").string());
    auto left = vl::io::loadNir(*capture, vl::io::View::Left, capture->nirFrames.front());
    auto right = vl::io::loadNir(*capture, vl::io::View::Right, capture->nirFrames.front());
    auto grayLeft = vl::io::loadGray(*capture, vl::io::View::Left);
    auto grayRight = vl::io::loadGray(*capture, vl::io::View::Right);
    if (!rig || !left || !right || !grayLeft || !grayRight) {
        std::fprintf(stderr, "simulated capture: calib.yaml or an image failed to load\n");
        return std::nullopt;
    }
    Scene scene{*rig, *left, *right, nullptr, 0};
    const auto t = Clock::now();
    vl::structured_light::SkinScanner scanner(scene.rig, *capture->gray, {});
    auto skin = scanner.scan(*grayLeft, *grayRight);
    if (!skin) {
        std::fprintf(stderr, "skin scan: %s\n", skin.error().message.c_str());
        return std::nullopt;
    }
    scene.scanMs = msSince(t);
    scene.skin = *skin;
    return scene;
}

const Scene* scene() {
    static const std::optional<Scene> loaded = []() -> std::optional<Scene> {
        cv::setNumThreads(1);
        const fs::path dir =
            fs::temp_directory_path() / ("veinlight-stereo-bench-" + std::to_string(::getpid()));
        vl::sim::CaptureSpec spec;
        spec.seed = 1;
        spec.writeGroundTruth = false;
        std::optional<Scene> s;
        if (auto r = vl::sim::renderCapture(spec, dir); r)
            s = loadScene(dir);
        else
            std::fprintf(stderr, "simulator: %s\n", r.error().message.c_str());
        std::error_code ec;
        fs::remove_all(dir, ec);
        return s;
    }();
    return loaded ? &*loaded : nullptr;
}

// The scene, or null with the benchmark marked skipped.
const Scene* sceneOrSkip(benchmark::State& state) {
    const Scene* s = scene();
    if (!s)
        state.SkipWithError("no simulated capture");
    return s;
}

// Everything one stereo stream keeps from frame to frame (what a worker would own).
struct Stream {
    explicit Stream(const Scene& s, bool rightOnItsThread = false)
        : right(seg::SegmentationParams{}, seg::SegmentationOutputs{.mask = false},
                rightOnItsThread)
        , reconstructor(s.rig) {
        const auto t = Clock::now();
        reconstructor.setSkin(s.skin);
        setSkinMs = msSince(t);
        // As the daemon once the skin is scanned: its shading divided out of both views.
        for (int view = 0; view < 2; ++view)
            if (auto map = vl::structured_light::skinShading(*s.skin, s.rig, view)) {
                if (view == 0)
                    left.setShading(*map);
                else
                    right.setShading(*map);
            }
    }
    seg::Segmenter left;
    seg::SegmentationResult leftResult;
    vl::service::SegmentationThread right;
    [[nodiscard]] const seg::SegmentationResult& rightResult() const { return right.result(); }
    st::VeinReconstructor reconstructor;
    st::VeinFrame frame;
    cv::Mat projectorFrame;
    double setSkinMs = 0; // the prior from the skin model, once per scan
};

// As StereoOverlayPipeline::process: the right view started (on its thread, or run in wait()
// when the stream has none), the left one segmented here.
vl::Status segmentBoth(const Scene& s, Stream& k) {
    k.right.start(s.right);
    vl::Status left = k.left.run(s.left, cv::Mat(), k.leftResult, {.mask = false});
    vl::Status right = k.right.wait();
    return left ? right : left;
}

vl::Status reconstruct(const Scene& s, Stream& k, double segmentationMs, bool withImages) {
    st::StereoFrame f;
    f.left = &k.leftResult.graph;
    f.right = &k.rightResult().graph;
    if (withImages) {
        f.leftImage = &s.left;
        f.rightImage = &s.right;
    }
    f.segmentationMs = segmentationMs;
    return k.reconstructor.reconstruct(f, k.frame);
}

// Both views segmented and reconstructed once, as the benchmarks that start from a full
// reconstruction need; false with the benchmark marked skipped.
bool reconstructedOrSkip(benchmark::State& state, const Scene& s, Stream& k, bool withImages) {
    if (auto r = segmentBoth(s, k); !r) {
        state.SkipWithError(r.error().message.c_str());
        return false;
    }
    if (auto r = reconstruct(s, k, 0, withImages); !r) {
        state.SkipWithError(r.error().message.c_str());
        return false;
    }
    return true;
}

// The scene's projector renderer, or none with the benchmark marked skipped.
std::optional<vl::render::VeinProjector> projectorOrSkip(benchmark::State& state, const Scene& s) {
    auto projector = vl::render::VeinProjector::create(s.rig);
    if (!projector) {
        state.SkipWithError(projector.error().message.c_str());
        return std::nullopt;
    }
    return std::move(*projector);
}

// Means of the per-frame figures over the timed iterations.
struct Sums {
    double segmentation = 0, matching = 0, triangulation = 0, fitting = 0, depth = 0, tracking = 0,
           rendering = 0;
    void addReconstruction(const st::ReconstructionTiming& t) {
        matching += t.matchingMs;
        triangulation += t.triangulationMs;
        fitting += t.fittingMs;
        depth += t.depthMs;
        tracking += t.trackingMs;
    }
    void report(benchmark::State& state, const Stream& k) const {
        const double n = static_cast<double>(state.iterations());
        if (segmentation > 0)
            state.counters["segmentation_ms"] = segmentation / n;
        state.counters["matching_ms"] = matching / n;
        state.counters["triangulation_ms"] = triangulation / n;
        state.counters["fitting_ms"] = fitting / n;
        state.counters["depth_ms"] = depth / n;
        if (tracking > 0)
            state.counters["tracking_ms"] = tracking / n;
        if (rendering > 0)
            state.counters["rendering_ms"] = rendering / n;
        state.counters["pairs"] = k.frame.report.pairs;
        state.counters["veins"] = static_cast<double>(k.frame.veins.veins.size());
    }
};

constexpr int kWarmUp = 3; // buffers sized, k-means centroids settled

void BM_SegmentBothViews(benchmark::State& state) {
    cv::setNumThreads(1);
    const Scene* s = sceneOrSkip(state);
    if (!s)
        return;
    Stream k(*s);
    for (int i = 0; i < kWarmUp; ++i)
        (void)segmentBoth(*s, k);
    std::array<double, static_cast<size_t>(seg::Stage::kCount)> sum{};
    double left = 0, right = 0;
    for (auto _ : state) {
        if (auto r = segmentBoth(*s, k); !r) {
            state.SkipWithError(r.error().message.c_str());
            return;
        }
        for (size_t i = 0; i < sum.size(); ++i)
            sum[i] += k.leftResult.timing.ms[i] + k.rightResult().timing.ms[i];
        left += k.leftResult.timing.totalMs;
        right += k.rightResult().timing.totalMs;
        benchmark::DoNotOptimize(k.rightResult().graph.points.data());
    }
    const double n = static_cast<double>(state.iterations());
    for (size_t i = 0; i < sum.size(); ++i) // both views summed
        state.counters[std::string(seg::stageName(static_cast<seg::Stage>(i))) + "_ms"] =
            sum[i] / n;
    state.counters["left_ms"] = left / n;
    state.counters["right_ms"] = right / n;
    state.counters["branches"] = static_cast<double>(k.leftResult.graph.branches.size() +
                                                     k.rightResult().graph.branches.size());
}
BENCHMARK(BM_SegmentBothViews)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Reconstruct(benchmark::State& state) {
    cv::setNumThreads(1);
    const Scene* s = sceneOrSkip(state);
    if (!s)
        return;
    const bool withImages = state.range(0) != 0;
    Stream k(*s);
    if (auto r = segmentBoth(*s, k); !r) {
        state.SkipWithError(r.error().message.c_str());
        return;
    }
    for (int i = 0; i < kWarmUp; ++i)
        (void)reconstruct(*s, k, 0, withImages);
    Sums sums;
    for (auto _ : state) {
        if (auto r = reconstruct(*s, k, 0, withImages); !r) {
            state.SkipWithError(r.error().message.c_str());
            return;
        }
        sums.addReconstruction(k.frame.report.timing);
        benchmark::DoNotOptimize(k.frame.veins.samples.data());
    }
    sums.report(state, k);
    state.counters["left_points"] = k.frame.report.match.leftPoints;
    state.counters["right_points"] = k.frame.report.match.rightPoints;
    state.counters["set_skin_ms"] = k.setSkinMs; // once per scan, not per frame
    state.counters["skin_scan_ms"] = s->scanMs;  // likewise
}
BENCHMARK(BM_Reconstruct)
    ->ArgName("tracker_seed")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Render(benchmark::State& state) {
    cv::setNumThreads(1);
    const Scene* s = sceneOrSkip(state);
    if (!s)
        return;
    auto projector = projectorOrSkip(state, *s);
    if (!projector)
        return;
    Stream k(*s);
    if (!reconstructedOrSkip(state, *s, k, false))
        return;
    for (int i = 0; i < kWarmUp; ++i)
        (void)projector->draw(k.frame.veins, k.projectorFrame);
    vl::render::ProjectionStats ps;
    for (auto _ : state) {
        ps = projector->draw(k.frame.veins, k.projectorFrame);
        benchmark::DoNotOptimize(k.projectorFrame.data);
    }
    state.counters["veins"] = ps.veins;
    state.counters["pixels"] = ps.pixels;
}
BENCHMARK(BM_Render)->Unit(benchmark::kMillisecond)->UseRealTime();

// The vote that holds a resting hand's frames steady (render/steady_overlay.h): three frames of
// the scene's veins, each with another third of them left out, in turn (every pixel read, the
// missed veins filled from the history).
void BM_SteadyOverlay(benchmark::State& state) {
    const Scene* s = sceneOrSkip(state);
    if (!s)
        return;
    auto projector = projectorOrSkip(state, *s);
    if (!projector)
        return;
    Stream k(*s);
    if (!reconstructedOrSkip(state, *s, k, false))
        return;
    std::array<cv::Mat, 3> drawn;
    for (size_t n = 0; n < drawn.size(); ++n) {
        vl::stereo::VeinSet veins = k.frame.veins; // the samples stay; the curves thinned
        veins.veins.clear();
        for (size_t v = 0; v < k.frame.veins.veins.size(); ++v)
            if (v % drawn.size() != n)
                veins.veins.push_back(k.frame.veins.veins[v]);
        drawn[n] = cv::Mat(k.projectorFrame.size(), CV_8UC3, cv::Scalar::all(0));
        (void)projector->draw(veins, drawn[n]);
    }
    vl::render::SteadyOverlay steady(3);
    cv::Mat frame = drawn[0].clone();
    size_t i = 0;
    for (auto _ : state) {
        state.PauseTiming();
        drawn[i++ % drawn.size()].copyTo(frame);
        state.ResumeTiming();
        steady.apply(frame);
        benchmark::DoNotOptimize(frame.data);
    }
}
BENCHMARK(BM_SteadyOverlay)->Unit(benchmark::kMillisecond)->UseRealTime();

// The hand's global shift (what the worker measures on every NIR frame, twice: frame to frame, and
// against the frame its skin is judged by), the scene moved 8 px and 60 px in turn; counter
// `error_px`: the mean distance of the measured shift from the true one.
void BM_GlobalMotion(benchmark::State& state) {
    const Scene* s = sceneOrSkip(state);
    if (!s)
        return;
    vl::tracking::GlobalMotionParams params;
    if (state.range(0) == 1) {
        params.coarseLevel = false;
        params.iterations = 4;
    }
    vl::tracking::GlobalMotionEstimator estimator(s->left.size(), params);
    estimator.setReference(s->left);
    const std::array<cv::Point2d, 2> moves{cv::Point2d(8, 0), cv::Point2d(48, 36)};
    std::array<cv::Mat, 2> moved;
    for (size_t i = 0; i < moves.size(); ++i)
        cv::warpAffine(s->left, moved[i], cv::Matx23d(1, 0, moves[i].x, 0, 1, moves[i].y),
                       s->left.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    double error = 0;
    size_t i = 0;
    for (auto _ : state) {
        const size_t k = i++ % moves.size();
        const vl::tracking::GlobalMotion m = estimator.compareToReference(moved[k]);
        error += cv::norm(m.shiftPx - moves[k]);
        benchmark::DoNotOptimize(m.shiftPx);
    }
    state.counters["error_px"] = error / static_cast<double>(std::max<size_t>(i, 1));
}
BENCHMARK(BM_GlobalMotion)->ArgName("levels")->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// A frame the tracker follows (VeinReconstructor::track, then the veins drawn), as the daemon
// draws the hand while it moves off its skin scan: started from a full reconstruction of the
// scene, it follows the pair shifted by 2 and by 5 px in turn, so that each frame lies 3 px
// from where the last one put the hand (a brisk hand at 30 fps; the simulated `moving` hand
// moves 4 mm, ~25 px, in 1.5 s).
void BM_TrackedFrame(benchmark::State& state) {
    cv::setNumThreads(1);
    const Scene* s = sceneOrSkip(state);
    if (!s)
        return;
    auto projector = projectorOrSkip(state, *s);
    if (!projector)
        return;
    Stream k(*s);
    if (!reconstructedOrSkip(state, *s, k, true))
        return;
    std::array<std::array<cv::Mat, 2>, 2> shifted;
    for (size_t i = 0; i < 2; ++i) {
        const cv::Matx23d by(1, 0, i == 0 ? 2.0 : 5.0, 0, 1, 0);
        cv::warpAffine(s->left, shifted[i][0], by, s->left.size(), cv::INTER_LINEAR,
                       cv::BORDER_REPLICATE);
        cv::warpAffine(s->right, shifted[i][1], by, s->right.size(), cv::INTER_LINEAR,
                       cv::BORDER_REPLICATE);
    }
    double trackMs = 0, drawMs = 0;
    int survivors = 0;
    size_t next = 0;
    for (auto _ : state) {
        const auto& pair = shifted[next];
        next ^= 1;
        const auto t = Clock::now();
        if (auto r = k.reconstructor.track(pair[0], pair[1], k.frame); !r) {
            state.SkipWithError(r.error().message.c_str());
            return;
        }
        const auto t1 = Clock::now();
        (void)projector->draw(k.frame.veins, k.projectorFrame, &k.frame.unmeasured);
        trackMs += std::chrono::duration<double, std::milli>(t1 - t).count();
        drawMs += msSince(t1);
        survivors = k.frame.report.track.survivors;
        benchmark::DoNotOptimize(k.projectorFrame.data);
    }
    const double n = static_cast<double>(state.iterations());
    state.counters["tracking_ms"] = trackMs / n;
    state.counters["rendering_ms"] = drawMs / n;
    state.counters["pairs"] = k.frame.report.track.pairs;
    state.counters["survivors"] = survivors;
}
BENCHMARK(BM_TrackedFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Fallback2d(benchmark::State& state) {
    cv::setNumThreads(1);
    const Scene* s = sceneOrSkip(state);
    if (!s)
        return;
    auto warp = vl::render::buildPlaneWarp(s->rig, 350.0);
    if (!warp) {
        state.SkipWithError(warp.error().message.c_str());
        return;
    }
    if (state.range(0) == 0)
        warp->tileSources.clear();
    // The same settings the overlay's own segmenter has, timed apart from it.
    seg::Segmenter segmenter{seg::SegmentationParams{}};
    seg::SegmentationResult segmented;
    vl::render::CenterlineBandParams band;
    if (state.range(1) == 0)
        band.widthScale = 0.0; // the mask
    vl::service::PlaneOverlayPipeline pipeline(seg::SegmentationParams{}, *warp, band);
    const vl::service::OverlayContext context; // no skin scan: the plane warp
    cv::Mat projectorFrame(warp->projectorSize, CV_8UC3);
    for (int i = 0; i < kWarmUp; ++i)
        (void)pipeline.process(s->left, s->right, context, projectorFrame);
    for (auto _ : state) {
        auto r = pipeline.process(s->left, s->right, context, projectorFrame);
        if (!r) {
            state.SkipWithError(r.error().message.c_str());
            return;
        }
        benchmark::DoNotOptimize(projectorFrame.data);
    }
    // The split, measured after the timed loop on the same objects' twins.
    double segmentMs = 0, drawMs = 0;
    constexpr int kSplit = 10;
    for (int i = 0; i < kSplit; ++i) {
        const auto t = Clock::now();
        (void)segmenter.run(s->left, cv::Mat(), segmented, {.mask = pipeline.drawsMask()});
        segmentMs += msSince(t);
        auto r = pipeline.draw(segmented, context, projectorFrame);
        drawMs += r ? r->elapsedMs : 0.0;
    }
    state.counters["segmentation_ms"] = segmentMs / kSplit;
    state.counters["draw_ms"] = drawMs / kSplit;
}
BENCHMARK(BM_Fallback2d)
    ->ArgNames({"tiled", "band"})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Args({0, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The whole per-frame path: segment (one or two threads), reconstruct, render.
void runFrame(benchmark::State& state, bool twoThreads) {
    cv::setNumThreads(1);
    const bool withImages = state.range(0) != 0;
    const Scene* s = sceneOrSkip(state);
    if (!s)
        return;
    auto projector = vl::render::VeinProjector::create(s->rig);
    if (!projector) {
        state.SkipWithError(projector.error().message.c_str());
        return;
    }
    Stream k(*s, twoThreads);
    const auto frame = [&](Sums* sums) -> vl::Status {
        const auto t = Clock::now();
        if (auto r = segmentBoth(*s, k); !r)
            return r;
        const double segmentationMs = msSince(t);
        if (auto r = reconstruct(*s, k, segmentationMs, withImages); !r)
            return r;
        const auto ps = projector->draw(k.frame.veins, k.projectorFrame);
        if (sums) {
            sums->segmentation += segmentationMs;
            sums->addReconstruction(k.frame.report.timing);
            sums->rendering += ps.ms;
        }
        return {};
    };
    for (int i = 0; i < kWarmUp; ++i)
        (void)frame(nullptr);
    Sums sums;
    for (auto _ : state) {
        if (auto r = frame(&sums); !r) {
            state.SkipWithError(r.error().message.c_str());
            return;
        }
        benchmark::DoNotOptimize(k.projectorFrame.data);
    }
    sums.report(state, k);
}

void BM_Frame_OneThread(benchmark::State& state) {
    runFrame(state, false);
}
void BM_Frame_TwoThreads(benchmark::State& state) {
    runFrame(state, true);
}
BENCHMARK(BM_Frame_OneThread)
    ->ArgName("tracker_seed")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Frame_TwoThreads)
    ->ArgName("tracker_seed")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

} // namespace

BENCHMARK_MAIN();
