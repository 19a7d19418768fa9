// sim_bench.cpp - how fast the simulated rig renders.
//
// Live: SimRig::render of 1280x1024 views (the daemon needs a stereo pair in well under 33 ms on
// one core for 30 fps). The render itself is single-threaded; cv::setNumThreads(1) keeps the
// one-off precompute from borrowing the second core while the timings run.
// Capture: renderCapture of a full hand capture directory (<= 30 s on the 2-core dev machine).
// RestMaps: the maps of one demo rest, as the live rig's background thread computes them.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <unistd.h>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "hal/sim/capture_renderer.h"
#include "hal/sim/motion_script.h"
#include "hal/sim/rest_maps.h"
#include "hal/sim/sim_rig.h"

namespace {

// The shared 2-core machine is rarely quiet: the fastest repetition is the figure closest to the
// render's own cost (run with --benchmark_repetitions=N).
double fastest(const std::vector<double>& v) {
    return *std::min_element(v.begin(), v.end());
}

using vl::io::View;
using vl::sim::Illumination;
using vl::sim::SimRig;
using vl::sim::SimRigOptions;

SimRig& rig(const std::string& motion) {
    static std::unique_ptr<SimRig> still, moving;
    std::unique_ptr<SimRig>& r = motion == "still" ? still : moving;
    if (!r) {
        SimRigOptions o;
        o.seed = 1;
        o.motion = motion;
        r = SimRig::create(o);
    }
    return *r;
}

void BM_LiveView(benchmark::State& state) {
    SimRig& r = rig("still");
    cv::Mat out(r.cameraSize(), CV_8UC1);
    const Illumination nir;
    double t = 0;
    for (auto _ : state) {
        r.render(View::Left, t, 0.008, 2.0, nir, out);
        t += 1.0 / 30;
        benchmark::DoNotOptimize(out.data);
    }
}
BENCHMARK(BM_LiveView)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);

void BM_LiveStereoPair(benchmark::State& state) {
    SimRig& r = rig(state.range(0) ? "moving" : "still");
    cv::Mat left(r.cameraSize(), CV_8UC1), right(r.cameraSize(), CV_8UC1);
    const Illumination nir;
    double t = 0;
    for (auto _ : state) {
        r.render(View::Left, t, 0.008, 2.0, nir, left);
        r.render(View::Right, t, 0.008, 2.0, nir, right);
        t += 1.0 / 30;
        benchmark::DoNotOptimize(left.data);
        benchmark::DoNotOptimize(right.data);
    }
    state.counters["pairs_per_s"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LiveStereoPair)
    ->Arg(0)
    ->Arg(1)
    ->ArgNames({"moving"})
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", fastest);

// A scan frame: LEDs off, the projector showing a Gray-code pattern for the whole exposure.
void BM_LiveStereoPairWithProjector(benchmark::State& state) {
    SimRig& r = rig("still");
    cv::Mat left(r.cameraSize(), CV_8UC1), right(r.cameraSize(), CV_8UC1);
    cv::Mat pattern(720, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int x = 0; x < 1280; x += 8)
        cv::rectangle(pattern, {x, 0, 4, 720}, cv::Scalar(255, 255, 255), cv::FILLED);
    Illumination scan;
    scan.nirLedFraction = 0;
    scan.projectorCount = 1;
    scan.projector[0] = {&pattern, 1.0};
    double t = 0;
    for (auto _ : state) {
        r.render(View::Left, t, 0.006, 1.0, scan, left);
        r.render(View::Right, t, 0.006, 1.0, scan, right);
        t += 1.0 / 30;
        benchmark::DoNotOptimize(left.data);
    }
}
BENCHMARK(BM_LiveStereoPairWithProjector)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", fastest);

void BM_SimRigPrecompute(benchmark::State& state) {
    for (auto _ : state) {
        SimRigOptions o;
        o.seed = 2;
        o.restRenders = false; // the precompute alone
        auto r = SimRig::create(o);
        benchmark::DoNotOptimize(r.get());
    }
}
BENCHMARK(BM_SimRigPrecompute)->Unit(benchmark::kSecond)->Iterations(1);

// The maps of one demo rest as the live rig's background thread computes them: serially, in
// one thread (it has a rest and a move, 4.5 s by default, 10 s in config/demo.toml).
void BM_RestMapsOneThread(benchmark::State& state) {
    vl::sim::SceneOptions so;
    const vl::sim::Scene scene = vl::sim::makeHandScene(2, so);
    const vl::sim::RigRays rays = vl::sim::makeRigRays(scene);
    vl::sim::MotionOptions mo;
    mo.script = "demo";
    const auto motion = vl::sim::MotionScript::make(mo);
    vl::sim::RestMapsRequest request;
    request.parallel = false;
    for (auto _ : state) {
        auto maps = vl::sim::computeRestMaps(scene, rays, 1, motion->restOffset(1), request);
        benchmark::DoNotOptimize(maps.get());
    }
}
BENCHMARK(BM_RestMapsOneThread)->Unit(benchmark::kSecond)->Iterations(1);

// One full hand capture: calib.yaml, one NIR pair, 2 x 44 Gray-code images, ground truth.
void BM_CaptureDirectory(benchmark::State& state) {
    const auto root = std::filesystem::temp_directory_path() /
                      ("veinlight_sim_bench_" + std::to_string(::getpid()));
    int run = 0;
    for (auto _ : state) {
        vl::sim::CaptureSpec spec;
        spec.seed = 1;
        const auto s = vl::sim::renderCapture(spec, root / std::to_string(run++));
        if (!s)
            state.SkipWithError(s.error().message.c_str());
    }
    std::filesystem::remove_all(root);
}
BENCHMARK(BM_CaptureDirectory)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

} // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
