// simulate_command.cpp - `veinlight simulate`: a capture directory of the simulated rig, with
// its ground truth in DIR/gt/ (docs/simulator.md).
#include <chrono>
#include <cstdio>
#include <string>

#include "daemon/cli/arg_parser.h"
#include "daemon/cli/commands.h"
#include "hal/sim/capture_renderer.h"

namespace vl::cli {

namespace {

Expected<cv::Size> parseSize(const std::string& option, const std::string& text) {
    int w = 0, h = 0;
    char x = 0;
    int consumed = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%n", &w, &x, &h, &consumed) != 3 || x != 'x' ||
        consumed != static_cast<int>(text.size()))
        return Error::badInput("--" + option + ": \"" + text + "\" is not WIDTHxHEIGHT");
    if (w < 64 || h < 64 || w > 8192 || h > 8192)
        return Error::badInput("--" + option + ": " + text + " out of range 64 .. 8192 a side");
    return cv::Size(w, h);
}

// An option that only means something for some kinds is an error for the others.
Status onlyFor(const ParsedArgs& args, const char* option, bool allowed, const char* kinds) {
    if (args.has(option) && !allowed)
        return Error::badInput(std::string("--") + option + " applies to --kind " + kinds +
                               " only");
    return {};
}

} // namespace

int runSimulate(int argc, char** argv) {
    ArgParser parser(
        "veinlight simulate --kind hand|plane|calib --out DIR [--seed N] [--frames K] "
        "[--tilt DEG] [options]",
        "Renders a capture directory of the simulated rig (shared/spec/capture-format.md) with\n"
        "its ground truth in DIR/gt/ (docs/simulator.md). One seed = one rig and one hand;\n"
        "hand, plane and calib captures with the same seed share the rig.");
    parser
        .option("kind", "hand (NIR pairs + Gray codes of a hand), plane (a tilted matte plane) or "
                        "calib (chessboard poses with their Gray codes)")
        .option("out", "the capture directory to write (must not exist, or be empty)")
        .option("seed", "scene seed, 0 .. 2147483647 (default 1)")
        .option("frames", "hand/plane: NIR frames, 1 .. 10000 (default 1)")
        .option("motion",
                "hand/plane: still | tremor | moving | demo over the frames (default still)")
        .option("amplitude", "hand/plane: peak motion in mm, 0 .. 50 (default 4)")
        .option("fps", "hand/plane: frame rate of the sequence (default 30)")
        .option("tilt", "plane: angle of its normal to the rig's axis, degrees 0 .. 70 (default 0)")
        .option("tilt-azimuth", "plane: direction of the tilt axis, degrees (0 = the baseline)")
        .option("poses", "calib: board poses, 3 .. 50 (default 8)")
        .flag("camera-calib", "calib: put the true camera nodes into CALIB/calib.yaml")
        .option("pixels-per-code",
                "Gray-code stripe width in projector pixels, 1 .. 64 (default 2)")
        .option("camera-size", "camera image size WIDTHxHEIGHT (default 1280x1024)")
        .option("projector-size", "projector image size WIDTHxHEIGHT (default 1280x720)")
        .option("without", "hand: leave parts of the scene out, to measure what they cost a "
                           "method: tendons, marks, texture, noise (comma-separated; "
                           "docs/simulator.md)")
        .option("hand-turn", "hand: turn the hand further about the rig's axis, degrees (90 "
                             "= across the baseline; docs/simulator.md)")
        .flag("no-gray", "hand/plane: no gray/ set")
        .flag("no-nir", "hand/plane: no nir/ frames")
        .flag("no-gt", "no ground truth (gt/)");
    int status = 0;
    const auto args = parseCommandArgs(parser, "simulate", argc, argv, status);
    if (!args)
        return status;
    if (!args->positionals().empty())
        return fail("simulate",
                    Error::badInput("unexpected argument \"" + args->positionals().front() + "\""));
    const auto kindName = args->get("kind");
    if (!kindName)
        return fail("simulate", Error::badInput("--kind is required (hand, plane or calib)"));
    auto kind = sim::parseCaptureKind(*kindName);
    if (!kind)
        return fail("simulate", kind.error());
    const auto out = args->get("out");
    if (!out)
        return fail("simulate", Error::badInput("--out DIR is required"));

    sim::CaptureSpec spec;
    spec.kind = *kind;
    const bool calib = spec.kind == sim::CaptureKind::Calib;
    const bool plane = spec.kind == sim::CaptureKind::Plane;
    for (const char* o : {"frames", "motion", "amplitude", "fps", "no-gray", "no-nir"})
        if (auto s = onlyFor(*args, o, !calib, "hand or plane"); !s)
            return fail("simulate", s.error());
    for (const char* o : {"tilt", "tilt-azimuth"})
        if (auto s = onlyFor(*args, o, plane, "plane"); !s)
            return fail("simulate", s.error());
    for (const char* o : {"without", "hand-turn"})
        if (auto s = onlyFor(*args, o, spec.kind == sim::CaptureKind::Hand, "hand"); !s)
            return fail("simulate", s.error());
    for (const char* o : {"poses", "camera-calib"})
        if (auto s = onlyFor(*args, o, calib, "calib"); !s)
            return fail("simulate", s.error());

    auto seed = args->getInt("seed", 1, 0, 2147483647);
    auto frames = args->getInt("frames", 1, 1, 10000);
    auto amplitude = args->getDouble("amplitude", 4.0, 0, 50);
    auto fps = args->getDouble("fps", 30.0, 0.1, 1000);
    auto tilt = args->getDouble("tilt", 0, 0, 70);
    auto azimuth = args->getDouble("tilt-azimuth", 0, -360, 360);
    auto handTurn = args->getDouble("hand-turn", 0, -360, 360);
    auto poses = args->getInt("poses", 8, 3, 50);
    auto ppc = args->getInt("pixels-per-code", 2, 1, 64);
    for (const Error* e : {seed ? nullptr : &seed.error(), frames ? nullptr : &frames.error(),
                           amplitude ? nullptr : &amplitude.error(), fps ? nullptr : &fps.error(),
                           tilt ? nullptr : &tilt.error(), azimuth ? nullptr : &azimuth.error(),
                           handTurn ? nullptr : &handTurn.error(), poses ? nullptr : &poses.error(),
                           ppc ? nullptr : &ppc.error()})
        if (e)
            return fail("simulate", *e);
    spec.seed = static_cast<uint64_t>(*seed);
    spec.frames = *frames;
    spec.motion = args->get("motion", "still");
    spec.motionAmplitudeMm = *amplitude;
    spec.fps = *fps;
    spec.tiltDeg = *tilt;
    spec.tiltAzimuthDeg = *azimuth;
    spec.handTurnDeg = *handTurn;
    spec.poses = *poses;
    spec.calibIncludeCameras = args->has("camera-calib");
    spec.pixelsPerCode = *ppc;
    spec.writeGray = !args->has("no-gray");
    spec.writeNir = !args->has("no-nir");
    spec.writeGroundTruth = !args->has("no-gt");
    if (auto list = args->get("without")) {
        auto without = sim::parseSceneAblation(*list);
        if (!without)
            return fail("simulate", without.error().in("--without"));
        spec.without = *without;
    }
    if (auto s = args->get("camera-size")) {
        auto size = parseSize("camera-size", *s);
        if (!size)
            return fail("simulate", size.error());
        spec.cameraSize = *size;
    }
    if (auto s = args->get("projector-size")) {
        auto size = parseSize("projector-size", *s);
        if (!size)
            return fail("simulate", size.error());
        spec.projectorSize = *size;
    }
    if (auto s = sim::validateCaptureSpec(spec); !s)
        return fail("simulate", s.error());

    const auto start = std::chrono::steady_clock::now();
    if (auto s = sim::renderCapture(spec, *out); !s)
        return fail("simulate", s.error());
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("wrote %s: %s, seed %llu, %s in %.1f s\n", out->c_str(),
                sim::captureKindName(spec.kind), static_cast<unsigned long long>(spec.seed),
                calib ? (std::to_string(spec.poses) + " board poses").c_str()
                      : ((spec.writeNir ? std::to_string(spec.frames) + " NIR pair(s)"
                                        : std::string("no NIR")) +
                         (spec.writeGray ? " + Gray codes" : ""))
                            .c_str(),
                seconds);
    return 0;
}

} // namespace vl::cli
