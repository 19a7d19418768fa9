// track_eval.cpp - what the daemon projects while a hand moves, scored frame by frame on
// simulated sequences (sequence_replay.h; `veinlight simulate --kind hand --frames K --motion M`
// writes each frame's projector footprint in gt/frames/NNNN/).
//
//   track_eval CAPTURE... [--skin-at K] [--set section.key=value]...
//
// The pipeline is configured by config/veinlight.toml and the --set overrides. Each capture is
// replayed twice: as configured, and with stereo.track_max_frames_off_scan = 0 (the 2D overlay as
// soon as the hand leaves its scan). Each projector frame is scored like stereo_eval's: drawn
// pixels within 1 px of that frame's true footprint / true projector centreline drawn within
// 2 px, then averaged over the frames on and off the scan, with the share of the drawn pixels
// that changed from the frame before (the overlay's flicker). TRACK_EVAL_FRAMES=1 prints every
// frame, and the pipeline's debug log (why the veins were lost). `--skin-at K`: the skin (always
// scanned at frame 0's pose) reaches the pipeline only at frame K, as when the hand moves while
// its scan is decoded; frames before K are left out of the figures.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "daemon/config/config_loader.h"
#include "tests/stereo/sequence_replay.h"
#include "tests/support/test_support.h"

namespace fs = std::filesystem;
using namespace vl;

namespace {

struct Tally {
    int frames = 0, full = 0, tracked = 0, fallback = 0, black = 0;
    double precision = 0, recall = 0; // sums; a black frame has recall 0 and no precision
    int precisionFrames = 0;
    std::vector<double> trackedMs; // the pipeline's time for a tracked frame
    double changed = 0;            // sum of changedShare over the frames that have one
    int changedFrames = 0;
    void add(const stereo_test::ReplayedFrame& f) {
        ++frames;
        if (f.changedShare >= 0) {
            changed += f.changedShare;
            ++changedFrames;
        }
        if (f.result.tracked)
            trackedMs.push_back(f.result.elapsedMs);
        if (!f.result.veinsFound || f.figures.drawnPixels == 0)
            ++black;
        else if (f.result.fallback)
            ++fallback;
        else if (f.result.tracked)
            ++tracked;
        else
            ++full;
        if (f.figures.drawnPixels > 0) {
            precision += f.figures.drawnWithin1px;
            ++precisionFrames;
        }
        recall += f.figures.centreDrawnWithin2px;
    }
    void print(const std::string& what) const {
        std::vector<double> ms = trackedMs;
        std::sort(ms.begin(), ms.end());
        std::printf("  %-26s %4d frames: 3d %4d, tracked %4d, 2d %4d, black %4d; drawn within 1 px "
                    "%.3f, centreline drawn within 2 px %.3f",
                    what.c_str(), frames, full, tracked, fallback, black,
                    precisionFrames ? precision / precisionFrames : 0.0,
                    frames ? recall / frames : 0.0);
        if (changedFrames)
            std::printf("; changed from the frame before %.3f", changed / changedFrames);
        if (!ms.empty())
            std::printf("; a tracked frame %.2f ms (median)", ms[ms.size() / 2]);
        std::printf("\n");
    }
};

struct Variant {
    std::string name;
    config::Config config;
    Tally onScan, offScan;
};

const char* modeName(const service::OverlayResult& r) {
    return !r.veinsFound ? "black" : r.fallback ? "2d" : r.tracked ? "tracked" : "3d";
}

int usage() {
    std::fprintf(stderr,
                 "usage: track_eval CAPTURE... [--skin-at K] [--set section.key=value]...\n");
    return 2;
}

} // namespace

int main(int argc, char** argv) {
    std::vector<fs::path> captures;
    std::vector<config::Override> overrides;
    int skinAt = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--set" && i + 1 < argc) {
            auto o = config::parseOverride(argv[++i]);
            if (!o) {
                std::fprintf(stderr, "%s\n", o.error().message.c_str());
                return 2;
            }
            overrides.push_back(*o);
        } else if (a == "--skin-at" && i + 1 < argc) {
            skinAt = std::atoi(argv[++i]);
            if (skinAt < 0)
                return usage();
        } else if (a.starts_with("-")) {
            return usage();
        } else {
            captures.emplace_back(a);
        }
    }
    if (captures.empty())
        return usage();
    const auto loaded =
        config::loadConfig((test::sourceDir() / "config" / "veinlight.toml").string(), overrides);
    if (!loaded.ok()) {
        for (const std::string& e : loaded.errors)
            std::fprintf(stderr, "%s\n", e.c_str());
        return 2;
    }
    const bool perFrame = std::getenv("TRACK_EVAL_FRAMES") != nullptr;
    if (perFrame)
        spdlog::set_level(spdlog::level::debug);
    std::vector<Variant> variants{{"as configured", loaded.config, {}, {}},
                                  {"2d once off the scan", loaded.config, {}, {}}};
    variants[1].config.stereo.track.maxFramesOffScan = 0;

    for (const fs::path& dir : captures) {
        auto sim = stereo_test::openSimulatedCapture(dir);
        if (!sim) {
            std::fprintf(stderr, "%s\n", sim.error().message.c_str());
            return 2;
        }
        auto skin = stereo_test::scanSkin(sim->capture, sim->rig, loaded.config);
        if (!skin) {
            std::fprintf(stderr, "%s: %s\n", dir.c_str(), skin.error().message.c_str());
            return 2;
        }
        std::printf("%s: %zu frames\n", dir.c_str(), sim->capture.nirFrames.size());
        for (Variant& v : variants) {
            auto frames = stereo_test::replaySequence(*sim, *skin, v.config, skinAt);
            if (!frames) {
                std::fprintf(stderr, "%s: %s\n", dir.c_str(), frames.error().message.c_str());
                return 2;
            }
            Tally on, off;
            for (const stereo_test::ReplayedFrame& f : *frames) {
                if (!f.skinKnown)
                    continue;
                (f.onScan ? on : off).add(f);
                (f.onScan ? v.onScan : v.offScan).add(f);
                if (perFrame)
                    std::printf("  %-22s frame %4d %s %-8s drawn %6d within 1 px %.3f, centreline "
                                "%.3f, %.1f ms\n",
                                v.name.c_str(), f.frame, f.onScan ? "on " : "off",
                                modeName(f.result), f.figures.drawnPixels, f.figures.drawnWithin1px,
                                f.figures.centreDrawnWithin2px, f.result.elapsedMs);
            }
            on.print(v.name + ", on the scan");
            off.print(v.name + ", off it");
        }
    }
    std::printf("all %zu captures:\n", captures.size());
    for (const Variant& v : variants) {
        v.onScan.print(v.name + ", on the scan");
        v.offScan.print(v.name + ", off it");
    }
    return 0;
}
