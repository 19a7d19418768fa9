// process_command.cpp - `veinlight process CAPTURE --out OUT`: the offline pipeline on a capture
// directory (shared/spec/capture-format.md).
//
// Each group of outputs has its own function that computes it in memory and stages it into
// one OutputSet: everything appears together at the end, or nothing does. Today that is the
// skin (OUT/skin.ply from gray/); the vein outputs (veins.json, the masks, projector.png from
// nir/) join as addVeinOutputs() with the stereo issue.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "daemon/cli/arg_parser.h"
#include "daemon/cli/commands.h"
#include "daemon/config/config_loader.h"
#include "hal/io/atomic_file.h"
#include "hal/io/capture_dir.h"
#include "hal/io/ply_file.h"
#include "pipeline/structured_light/skin_scanner.h"

namespace vl::cli {

namespace {

namespace fs = std::filesystem;
namespace sl = structured_light;

struct ProcessOptions {
    fs::path capture;
    fs::path out;
    io::PlyFormat plyFormat = io::PlyFormat::BinaryLittleEndian;
    sl::StructuredLightParams skin;
};

// What the run did, for the one summary line per output.
struct Summary {
    std::vector<std::string> lines;
};

// The images of one view's Gray-code set, in layout order, as 8-bit.
Expected<std::vector<cv::Mat>> grayImages(const io::Capture& capture, io::View view) {
    if (!capture.hasGrayView(view))
        return std::vector<cv::Mat>{};
    return io::loadGray(capture, view);
}

// OUT/skin.ply: the skin point cloud from gray/ (left camera frame, mm).
Status addSkinOutputs(const io::Capture& capture, const ProcessOptions& options, io::OutputSet& out,
                      Summary& summary) {
    const std::string calibFile = (capture.root / "calib.yaml").string();
    auto rig = capture.calib.rig(calibFile);
    if (!rig)
        return rig.error();
    const bool left = capture.hasGrayView(io::View::Left);
    const bool right = capture.hasGrayView(io::View::Right);
    if (!rig->hasProjector() && !(left && right))
        return Error::badInput(calibFile + ": no projector calibration, and gray/ holds only the " +
                               (left ? std::string("left") : std::string("right")) +
                               " view: nothing to triangulate against");
    const auto started = std::chrono::steady_clock::now();
    sl::SkinScanner scanner(*rig, *capture.gray, options.skin);
    for (const io::View view : {io::View::Left, io::View::Right}) {
        auto images = grayImages(capture, view);
        if (!images)
            return images.error();
        const auto which = view == io::View::Left ? sl::ScanView::Left : sl::ScanView::Right;
        if (auto s = scanner.decode(which, *images); !s)
            return s.error().in((capture.root / "gray").string() + "/" + io::viewName(view) +
                                "_*.png");
    }
    auto model = scanner.finish();
    if (!model)
        return model.error().in((capture.root / "gray").string());
    const auto& cloud = scanner.cloud();
    const auto& report = scanner.report();
    if (auto s =
            out.add("skin.ply", io::formatPly(cloud.points, options.plyFormat,
                                              "veinlight skin surface, left camera frame, mm"));
        !s)
        return s;
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
            .count();
    const auto& st = report.reconstruction;
    const auto& lv = report.left;
    char line[256];
    std::snprintf(line, sizeof line,
                  "skin.ply: %zu points (%d from the left view, %d from the right only); "
                  "%.1f %% of the lit left pixels decoded; %.0f ms",
                  cloud.points.size(), st.leftPoints, st.rightOnlyPoints,
                  lv.litPixels > 0 ? 100.0 * lv.decodedPixels / lv.litPixels : 0.0, ms);
    summary.lines.emplace_back(line);
    return {};
}

Expected<ProcessOptions> parseOptions(const ParsedArgs& args) {
    ProcessOptions o;
    o.capture = args.positionals().at(0);
    const auto out = args.get("out");
    if (!out)
        return Error::badInput("missing --out OUT (the folder for the results)");
    o.out = *out;
    if (args.has("ascii"))
        o.plyFormat = io::PlyFormat::Ascii;
    if (const auto path = args.get("config")) {
        const config::LoadReport report = config::loadConfig(*path);
        if (!report.ok())
            return Error::badInput(report.errors.front());
        o.skin = report.config.structuredLight;
    }
    return o;
}

} // namespace

int runProcess(int argc, char** argv) {
    ArgParser parser("veinlight process CAPTURE --out OUT [--config FILE] [--ascii]",
                     "Runs the pipeline on a capture directory (shared/spec/capture-format.md)\n"
                     "and writes its results to OUT: skin.ply (the skin point cloud, left camera\n"
                     "frame, mm) when the capture has gray/. All outputs appear together or, on\n"
                     "any error, none does.");
    parser.positional("CAPTURE", "the capture directory")
        .option("out", "the folder for the results (created if missing)")
        .option("config", "a veinlight.toml whose [structured_light] section to use")
        .flag("ascii", "write skin.ply as ASCII instead of binary_little_endian");
    auto args = parser.parse(argc, argv);
    if (!args)
        return fail("process", args.error());
    if (args->helpRequested()) {
        std::fputs(parser.help().c_str(), stdout);
        return 0;
    }
    auto options = parseOptions(*args);
    if (!options)
        return fail("process", options.error());
    auto capture = io::openCapture(options->capture);
    if (!capture)
        return fail("process", capture.error());
    if (!capture->gray)
        return fail("process",
                    Error::badInput((options->capture / "gray").string() +
                                    ": missing (the vein outputs from nir/ are not built yet)"));

    io::OutputSet out(options->out);
    Summary summary;
    if (auto s = addSkinOutputs(*capture, *options, out, summary); !s)
        return fail("process", s.error());
    if (auto s = out.commit(); !s)
        return fail("process", s.error());
    for (const auto& line : summary.lines)
        std::printf("%s/%s\n", options->out.string().c_str(), line.c_str());
    return 0;
}

} // namespace vl::cli
