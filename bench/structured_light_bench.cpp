// structured_light_bench.cpp - see structured_light.cmake.
//
// The simulated hand capture is rendered once into $TMPDIR/veinlight-bench/ (about 20 s) and
// reused by later runs. Timings are of in-memory images (PNG decoding excluded).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include <benchmark/benchmark.h>

#include "daemon/service/skin_state_builder.h"
#include "hal/io/capture_dir.h"
#include "hal/sim/capture_renderer.h"
#include "pipeline/calibration/calibration_check.h"
#include "pipeline/render/plane_warp.h"
#include "pipeline/render/surface_warp.h"
#include "pipeline/structured_light/skin_scanner.h"
#include "tests/structured_light/kamino410.h"

namespace {

namespace fs = std::filesystem;
namespace sl = vl::structured_light;

struct SimScan {
    vl::geometry::Rig rig;
    sl::GrayCodeLayout layout;
    std::vector<cv::Mat> left, right;
};

const SimScan* simScan() {
    static std::optional<SimScan> scan = []() -> std::optional<SimScan> {
        const char* tmp = std::getenv("TMPDIR");
        const fs::path dir = fs::path(tmp && *tmp ? tmp : "/tmp") / "veinlight-bench" / "sl_hand_5";
        if (!fs::exists(dir / "gray" / "patterns.yaml")) {
            std::fprintf(stderr, "rendering the simulated hand into %s ...\n", dir.c_str());
            std::error_code ec;
            fs::remove_all(dir, ec);
            fs::create_directories(dir.parent_path(), ec);
            vl::sim::CaptureSpec spec;
            spec.seed = 5;
            spec.writeNir = false;
            spec.writeGroundTruth = false;
            if (auto s = vl::sim::renderCapture(spec, dir); !s) {
                std::fprintf(stderr, "%s\n", s.error().message.c_str());
                return std::nullopt;
            }
        }
        auto capture = vl::io::openCapture(dir);
        if (!capture)
            return std::nullopt;
        auto rig = capture->calib.rig("calib.yaml");
        auto left = vl::io::loadGray(*capture, vl::io::View::Left);
        auto right = vl::io::loadGray(*capture, vl::io::View::Right);
        if (!rig || !left || !right)
            return std::nullopt;
        return SimScan{*rig, *capture->gray, *left, *right};
    }();
    return scan ? &*scan : nullptr;
}

// The capture, or null with the benchmark marked skipped.
const SimScan* simScanOrSkip(benchmark::State& state) {
    const SimScan* s = simScan();
    if (!s)
        state.SkipWithError("no simulated capture");
    return s;
}

// The split of the scanner's last scan.
void reportScan(benchmark::State& state, const sl::SkinScanner& scanner) {
    const auto& r = scanner.report();
    state.counters["decode_ms"] = r.decodeMs; // both views, summed
    state.counters["reconstruct_ms"] = r.reconstructMs;
    state.counters["model_ms"] = r.modelMs;
    state.counters["points"] = static_cast<double>(scanner.cloud().points.size());
}

// The calibration check on the scan's decoded views: `veinlight calibrate check`'s settings
// (arg 0) and the daemon's on every scan (arg 1: medians, grid step 16, every 2nd pixel).
void BM_CalibrationCheck(benchmark::State& state) {
    const SimScan* s = simScanOrSkip(state);
    if (!s)
        return;
    sl::SkinScanner scanner(s->rig, s->layout, sl::StructuredLightParams{});
    if (!scanner.decode(sl::ScanView::Left, s->left) ||
        !scanner.decode(sl::ScanView::Right, s->right)) {
        state.SkipWithError("decode failed");
        return;
    }
    const vl::calibration::CalibrationCheckParams params =
        state.range(0) == 1 ? vl::calibration::perScanCheckParams()
                            : vl::calibration::CalibrationCheckParams{};
    int stereo = 0;
    double epipolar = 0;
    for (auto _ : state) {
        auto check =
            vl::calibration::checkCalibration(s->rig, scanner.decoded(sl::ScanView::Left),
                                              scanner.decoded(sl::ScanView::Right), params);
        if (!check) {
            state.SkipWithError(check.error().message.c_str());
            return;
        }
        stereo = check->stereoMatches;
        epipolar = check->measures.front().value();
    }
    state.counters["stereo_points"] = stereo;
    state.counters["epipolar_px"] = epipolar;
}
BENCHMARK(BM_CalibrationCheck)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The daemon keeps one scanner and prepares it at start (SkinScanner::prepare); so do these
// benchmarks, and one scan more outside the timing: without it each repetition's mean carried
// its first two scans, which fault their memory in (250 and 230 ms against 75 ms on the build
// machine), and read 90-110 ms.
void warmUp(sl::SkinScanner& scanner, const SimScan& s) {
    scanner.prepare();
    (void)scanner.scan(s.left, s.right, 2);
}

// Decode both views and triangulate, one thread: the <= 100 ms target.
void BM_ScanStereo(benchmark::State& state) {
    const SimScan* s = simScanOrSkip(state);
    if (!s)
        return;
    sl::SkinScanner scanner(s->rig, s->layout, sl::StructuredLightParams{});
    warmUp(scanner, *s);
    for (auto _ : state) {
        if (!scanner.decode(sl::ScanView::Left, s->left) ||
            !scanner.decode(sl::ScanView::Right, s->right)) {
            state.SkipWithError("decode failed");
            return;
        }
        auto model = scanner.finish();
        benchmark::DoNotOptimize(model);
    }
    reportScan(state, scanner);
}
BENCHMARK(BM_ScanStereo)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same with the two views decoded on two threads (the daemon's two worker threads).
void BM_ScanStereoTwoThreads(benchmark::State& state) {
    const SimScan* s = simScanOrSkip(state);
    if (!s)
        return;
    sl::SkinScanner scanner(s->rig, s->layout, sl::StructuredLightParams{});
    warmUp(scanner, *s);
    for (auto _ : state) {
        bool rightOk = false;
        std::thread right([&] { rightOk = scanner.decode(sl::ScanView::Right, s->right).ok(); });
        const bool leftOk = scanner.decode(sl::ScanView::Left, s->left).ok();
        right.join();
        if (!leftOk || !rightOk) {
            state.SkipWithError("decode failed");
            return;
        }
        auto model = scanner.finish();
        benchmark::DoNotOptimize(model);
    }
}
BENCHMARK(BM_ScanStereoTwoThreads)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole scan on two threads through SkinScanner::scan(left, right, 2): the views decoded
// in parallel, the reconstruction split in two halves (the same cloud as one thread).
void BM_ScanStereoParallel(benchmark::State& state) {
    const SimScan* s = simScanOrSkip(state);
    if (!s)
        return;
    sl::SkinScanner scanner(s->rig, s->layout, sl::StructuredLightParams{});
    warmUp(scanner, *s);
    for (auto _ : state) {
        auto model = scanner.scan(s->left, s->right, 2);
        if (!model) {
            state.SkipWithError(model.error().message.c_str());
            return;
        }
        benchmark::DoNotOptimize(model);
    }
    reportScan(state, scanner);
    state.counters["wall_ms"] = scanner.report().wallMs;
}
BENCHMARK(BM_ScanStereoParallel)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DecodeOneView(benchmark::State& state) {
    const SimScan* s = simScanOrSkip(state);
    if (!s)
        return;
    sl::GrayCodeDecoder decoder(s->layout, sl::DecoderParams{});
    sl::DecodedView view;
    for (auto _ : state) {
        auto st = decoder.decode(s->left, view);
        benchmark::DoNotOptimize(st);
    }
    state.counters["decoded"] = view.stats.decodedPixels;
}
BENCHMARK(BM_DecodeOneView)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Reconstruct(benchmark::State& state) {
    const SimScan* s = simScanOrSkip(state);
    if (!s)
        return;
    sl::GrayCodeDecoder decoder(s->layout, sl::DecoderParams{});
    sl::DecodedView left, right;
    if (!decoder.decode(s->left, left) || !decoder.decode(s->right, right)) {
        state.SkipWithError("decode failed");
        return;
    }
    sl::ReconstructionParams params;
    params.stereoPerPixel = state.range(0) != 0;
    sl::SkinReconstructor reconstructor(s->rig, s->layout.columns(), s->layout.rows(), params);
    sl::SkinCloud cloud;
    const auto threads = static_cast<int>(state.range(1));
    for (auto _ : state) {
        auto st = reconstructor.reconstruct(&left, &right, cloud, threads);
        benchmark::DoNotOptimize(st);
    }
    state.counters["points"] = static_cast<double>(cloud.points.size());
}
BENCHMARK(BM_Reconstruct)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"stereo_per_pixel", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The capture and its skin model (two threads, as the daemon scans); a null model with the
// benchmark marked skipped.
struct Scanned {
    const SimScan* scan = nullptr;
    std::shared_ptr<const sl::SkinModel> model;
};
Scanned scannedOrSkip(benchmark::State& state) {
    const SimScan* s = simScanOrSkip(state);
    if (!s)
        return {};
    sl::SkinScanner scanner(s->rig, s->layout, sl::StructuredLightParams{});
    auto model = scanner.scan(s->left, s->right, 2);
    if (!model) {
        state.SkipWithError("scan failed");
        return {};
    }
    return {s, *model};
}

void BM_SkinModelQueries(benchmark::State& state) {
    const auto [s, model] = scannedOrSkip(state);
    if (!model)
        return;
    // Points 3 mm below the skin seen at a grid of left pixels.
    std::vector<cv::Vec3d> below;
    for (int y = 100; y < 1000; y += 40)
        for (int x = 100; x < 1200; x += 40)
            if (auto p = model->atPixel({double(x), double(y)}))
                below.push_back(p->point - 3.0 * p->normal);
    const cv::Vec3d projector = s->rig.leftToProjector->centre();
    size_t i = 0;
    for (auto _ : state) {
        const cv::Vec3d& p = below[i++ % below.size()];
        if (state.range(0) == 0)
            benchmark::DoNotOptimize(model->skinAbove(p));
        else
            benchmark::DoNotOptimize(model->alongRay(projector, p - projector));
    }
}
BENCHMARK(BM_SkinModelQueries)->Arg(0)->Arg(1)->ArgName("along_ray")->Unit(benchmark::kMicrosecond);

// What the daemon builds from every scan besides the model (Runtime::decodeScan): the warp of
// the left view through the scanned skin (projector rays cut with the skin on a grid of 8 px)
// and through the plane at the skin's median depth.
void BM_ScanWarps(benchmark::State& state) {
    const auto [s, model] = scannedOrSkip(state);
    if (!model)
        return;
    const bool surface = state.range(0) == 1;
    for (auto _ : state) {
        auto warp = surface ? vl::render::buildSurfaceWarp(s->rig, *model, 350.0, 8)
                            : vl::render::buildPlaneWarp(s->rig, 350.0, 1.0);
        if (!warp) {
            state.SkipWithError(warp.error().message.c_str());
            return;
        }
        benchmark::DoNotOptimize(warp->map1.data);
    }
}
BENCHMARK(BM_ScanWarps)->Arg(0)->Arg(1)->ArgName("surface")->Unit(benchmark::kMillisecond);

// All that the daemon builds from a scan's model for the worker (buildSkinState: both warps
// and both views' shading maps), on one thread and with the shading beside the warps.
void BM_SkinState(benchmark::State& state) {
    const auto [s, model] = scannedOrSkip(state);
    if (!model)
        return;
    vl::service::SkinStateSettings settings;
    settings.threads = static_cast<int>(state.range(0));
    vl::service::SkinStateReport report;
    for (auto _ : state) {
        auto built = vl::service::buildSkinState(s->rig, model, 1, settings, &report);
        benchmark::DoNotOptimize(built.get());
    }
    state.counters["warps_ms"] = report.warpMs;
    state.counters["shading_ms"] = report.shadingMs;
}
BENCHMARK(BM_SkinState)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Real captures: ours and OpenCV's decoder on the same images; counters hold the decoded and
// the correct (locally consistent) pixels of each.
const vl::test::KaminoCapture* kamino(int capture) {
    static std::optional<vl::test::KaminoCapture> loaded[vl::test::kKaminoCaptures];
    static bool tried[vl::test::kKaminoCaptures] = {};
    if (!tried[capture]) {
        tried[capture] = true;
        const char* env = std::getenv("VEINLIGHT_DATA_DIR");
        const fs::path dir =
            fs::path(env && *env ? env : VEINLIGHT_DATA_DIR_DEFAULT) / "procam_graycode_kamino410";
        if (auto c = vl::test::loadKaminoCapture(dir, capture))
            loaded[capture] = *c;
    }
    return loaded[capture] ? &*loaded[capture] : nullptr;
}

void BM_Kamino410Ours(benchmark::State& state) {
    const auto* c = kamino(static_cast<int>(state.range(0)));
    if (!c) {
        state.SkipWithError("procam_graycode_kamino410 not found (VEINLIGHT_DATA_DIR)");
        return;
    }
    sl::GrayCodeDecoder decoder(c->scheme.columns, c->scheme.rows, sl::DecoderParams{});
    sl::DecodedView view;
    for (auto _ : state) {
        auto st = decoder.decode(c->layoutOrder, view);
        benchmark::DoNotOptimize(st);
    }
    const cv::Mat lit = vl::test::kaminoLitMask(*c);
    cv::Mat mask = lit & (view.flags > 0);
    const auto ok = vl::test::localConsistency(view.u, view.v, mask);
    state.counters["lit"] = cv::countNonZero(lit);
    state.counters["decoded"] = cv::countNonZero(mask);
    state.counters["correct"] = ok.consistent;
}
BENCHMARK(BM_Kamino410Ours)
    ->DenseRange(0, vl::test::kKaminoCaptures - 1)
    ->ArgName("capture")
    ->Unit(benchmark::kMillisecond);

void BM_Kamino410OpenCv(benchmark::State& state) {
    const auto* c = kamino(static_cast<int>(state.range(0)));
    if (!c) {
        state.SkipWithError("procam_graycode_kamino410 not found (VEINLIGHT_DATA_DIR)");
        return;
    }
    auto pattern = vl::test::kaminoOpenCvPattern();
    vl::test::OpenCvDecoded out;
    cv::Mat lit;
    for (auto _ : state) {
        lit = vl::test::kaminoLitMask(*c); // OpenCV's shadow mask is part of its decoding
        vl::test::decodeWithOpenCv(*c, lit, *pattern, out);
    }
    const auto ok = vl::test::localConsistency(out.u, out.v, lit);
    state.counters["lit"] = cv::countNonZero(lit);
    state.counters["decoded"] = out.decoded;
    state.counters["correct"] = ok.consistent;
}
BENCHMARK(BM_Kamino410OpenCv)
    ->DenseRange(0, vl::test::kKaminoCaptures - 1)
    ->ArgName("capture")
    ->Unit(benchmark::kMillisecond);

// Not a timing: the acquisition time of one scan at a 60 Hz projector, one pattern per
// refresh, for the device layout (1280x720, pixels_per_code 1 and 2).
void BM_AcquisitionAt60Hz(benchmark::State& state) {
    const sl::GrayCodeLayout layout({1280, 720}, static_cast<int>(state.range(0)));
    for (auto _ : state)
        benchmark::DoNotOptimize(layout.patternCount());
    const int frames = layout.patternCount(); // 2 x (col_bits + row_bits) + 2
    state.counters["frames"] = frames;
    state.counters["acquisition_ms"] = 1000.0 * frames / 60.0;
}
BENCHMARK(BM_AcquisitionAt60Hz)->Arg(1)->Arg(2)->ArgName("pixels_per_code")->Iterations(1);

} // namespace

BENCHMARK_MAIN();
