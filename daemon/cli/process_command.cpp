// process_command.cpp - `veinlight process CAPTURE --out OUT [--frame N | --all]`: the offline
// pipeline on a capture directory (shared/spec/capture-format.md).
//
// Each group of outputs has its own function that computes it in memory and stages it into
// one OutputSet: everything appears together at the end, or nothing does.
//  - the skin: OUT/skin.ply from gray/ (and the skin model the veins' depth is measured against);
//  - the veins of one NIR frame: OUT/veins.json, left_mask.png, right_mask.png, veins_mesh.ply
//    and, when calib.yaml has the projector, projector.png. The first frame by default, frame N
//    with --frame, every frame with --all (each in OUT/frames/NNNN/, the first also in OUT/).
// Every input is read and checked (calib.yaml, every NIR image of the frames asked for, the Gray
// set) before anything is computed, so a bad capture costs one line and exit status 2 at once.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/cli/arg_parser.h"
#include "daemon/cli/commands.h"
#include "daemon/config/config_loader.h"
#include "daemon/service/segmentation_thread.h"
#include "hal/io/atomic_file.h"
#include "hal/io/capture_dir.h"
#include "hal/io/mesh_ply.h"
#include "hal/io/ply_file.h"
#include "hal/io/veins_json.h"
#include "pipeline/calibration/calibration_check.h"
#include "pipeline/render/depth_colours.h"
#include "pipeline/render/vein_projection.h"
#include "pipeline/segmentation/segmenter.h"
#include "pipeline/stereo/tube_mesh.h"
#include "pipeline/stereo/vein_reconstructor.h"
#include "pipeline/structured_light/skin_scanner.h"
#include "pipeline/structured_light/skin_shading.h"

namespace vl::cli {

namespace {

namespace fs = std::filesystem;
namespace sl = structured_light;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

struct ProcessOptions {
    fs::path capture;
    fs::path out;
    io::PlyFormat plyFormat = io::PlyFormat::BinaryLittleEndian;
    sl::StructuredLightParams skin;
    segmentation::SegmentationParams segmentation;
    stereo::StereoParams stereo;
    // threads (>= 2: the right view segmented on a second thread), check_calibration and its
    // limits
    config::PipelineConfig pipeline;
    std::optional<int> frame; // --frame N
    bool all = false;         // --all
};

// What the run did, for the one summary line per output.
struct Summary {
    std::vector<std::string> lines;
    std::vector<std::string> warnings;
};

// The files of the run, kept in memory until every output is computed: a late failure (a frame
// of --all, the skin) then leaves no directory and no file behind.
class PendingOutputs {
public:
    void add(const fs::path& dir, const std::string& name, std::string bytes) {
        files_.push_back({dir, name, std::move(bytes), cv::Mat()});
    }
    // `image` is copied: the stages reuse their buffers from frame to frame.
    void addPng(const fs::path& dir, const std::string& name, const cv::Mat& image) {
        files_.push_back({dir, name, std::string(), image.clone()});
    }
    // Stages every file next to its target, then renames them all into place.
    Status write() const {
        std::vector<std::unique_ptr<io::OutputSet>> sets;
        std::vector<fs::path> dirs;
        for (const File& f : files_) {
            const auto it = std::find(dirs.begin(), dirs.end(), f.dir);
            size_t i = static_cast<size_t>(it - dirs.begin());
            if (it == dirs.end()) {
                dirs.push_back(f.dir);
                sets.push_back(std::make_unique<io::OutputSet>(f.dir));
            }
            io::OutputSet& set = *sets[i];
            if (auto st = f.image.empty() ? set.add(f.name, f.bytes) : set.addPng(f.name, f.image);
                !st)
                return st;
        }
        for (auto& set : sets)
            if (auto st = set->commit(); !st)
                return st;
        return {};
    }

private:
    struct File {
        fs::path dir;
        std::string name;
        std::string bytes;
        cv::Mat image; // not empty: a PNG
    };
    std::vector<File> files_;
};

// The images of one view's Gray-code set, in layout order, as 8-bit.
Expected<std::vector<cv::Mat>> grayImages(const io::Capture& capture, io::View view) {
    if (!capture.hasGrayView(view))
        return std::vector<cv::Mat>{};
    return io::loadGray(capture, view);
}

// OUT/skin.ply: the skin point cloud from gray/ (left camera frame, mm); `model` receives the
// skin model for the veins' depth; `calibrationHolds` turns false when the scan contradicts
// the calibration (pipeline.check_calibration).
Status addSkinOutputs(const io::Capture& capture, const ProcessOptions& options,
                      PendingOutputs& out, Summary& summary,
                      std::shared_ptr<const sl::SkinModel>& model, bool& calibrationHolds) {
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
    const auto started = Clock::now();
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
    // The daemon's check on every scan: a calibration this scan contradicts makes every 3D
    // output wrong, however plausible it looks.
    if (options.pipeline.checkCalibration && rig->hasProjector()) {
        auto check = calibration::checkCalibration(
            *rig, scanner.decoded(sl::ScanView::Left), scanner.decoded(sl::ScanView::Right),
            calibration::perScanCheckParams(options.pipeline.calibrationMaxEpipolarPx,
                                            options.pipeline.calibrationMaxProjectorPx));
        if (check && !check->holds) {
            calibrationHolds = false;
            summary.warnings.push_back(calibFile + " does not hold on this capture's scan (" +
                                       check->reasonsLine() +
                                       "): the 3D veins, their depth and projector.png rest on "
                                       "it, the frames are segmented without the scan's shading "
                                       "(see `veinlight calibrate check`)");
        }
    }
    auto built = scanner.finish();
    if (!built)
        return built.error().in((capture.root / "gray").string());
    model = *built;
    const auto& cloud = scanner.cloud();
    const auto& report = scanner.report();
    out.add(options.out, "skin.ply",
            io::formatPly(cloud.points, options.plyFormat,
                          "veinlight skin surface, left camera frame, mm"));
    const double ms = msSince(started);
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

struct NirPair {
    int frame = 0;
    cv::Mat left, right;
};

// Everything the vein outputs need, made once for all frames.
struct VeinStage {
    VeinStage(const segmentation::SegmentationParams& params, int threads)
        : left(params)
        , right(params, {}, threads >= 2) {}
    geometry::Rig rig;
    segmentation::Segmenter left;
    segmentation::SegmentationResult leftResult;
    service::SegmentationThread right; // the daemon's: on a thread of its own with 2 threads
    std::unique_ptr<stereo::VeinReconstructor> reconstructor;
    std::optional<render::VeinProjector> projector;
    stereo::VeinFrame frame;
    cv::Mat projectorFrame;
};

// The scanned skin's shading of each view, divided out of its NIR frames before segmentation
// (skin_shading.h); a view it cannot be computed for is segmented as it is, with a warning.
void setSkinShading(const sl::SkinModel& skin, const geometry::Rig& rig,
                    const segmentation::SegmentationParams& params, VeinStage& stage,
                    Summary& summary) {
    sl::SkinShadingParams shading;
    shading.lightOffsetMm = params.ledRingOffsetMm;
    for (int view = 0; view < 2; ++view) {
        auto map = sl::skinShading(skin, rig, view, shading);
        if (!map) {
            summary.warnings.push_back(map.error().message + ": that view is segmented without it");
            continue;
        }
        if (view == 0)
            stage.left.setShading(*map);
        else
            stage.right.setShading(*map);
    }
}

// The vein outputs of one NIR pair, staged into each of `dirs` (OUT/, and with --all also
// OUT/frames/NNNN/).
Status addVeinOutputs(VeinStage& stage, const NirPair& pair, const ProcessOptions& options,
                      const std::vector<fs::path>& dirs, PendingOutputs& out, Summary& summary) {
    const auto t0 = Clock::now();
    stage.right.start(pair.right);
    const Status ls = stage.left.run(pair.left, cv::Mat(), stage.leftResult);
    const Status rs = stage.right.wait();
    if (!ls)
        return ls.error().in("left view of frame " + std::to_string(pair.frame));
    if (!rs)
        return rs.error().in("right view of frame " + std::to_string(pair.frame));
    const double segmentationMs = msSince(t0);
    const segmentation::SegmentationResult& rightResult = stage.right.result();
    stereo::StereoFrame f;
    f.left = &stage.leftResult.graph;
    f.right = &rightResult.graph;
    f.segmentationMs = segmentationMs;
    if (auto s = stage.reconstructor->reconstruct(f, stage.frame); !s)
        return s.error().in("frame " + std::to_string(pair.frame));
    const stereo::VeinSet& veins = stage.frame.veins;
    const auto& timing = stage.frame.report.timing;

    io::VeinsJsonTiming t;
    t.segmentationMs = segmentationMs;
    t.matchingMs = timing.matchingMs;
    t.reconstructionMs = timing.reconstructionMs();
    // The spec: projector.png when the projector is calibrated and veins were found.
    const bool drawn = stage.projector && !veins.veins.empty();
    if (drawn)
        t.renderingMs =
            stage.projector->draw(veins, stage.projectorFrame, &stage.frame.unmeasured).ms;
    const auto& ms = stage.frame.report.match;
    io::VeinsJsonExtras extras;
    extras.frameIndex = pair.frame;
    extras.stats = {{"left_centreline_points", ms.leftPoints},
                    {"right_centreline_points", ms.rightPoints},
                    {"matched_points", ms.measured},
                    {"bridged_points", ms.interpolated},
                    {"transfer_residual_px", ms.residualSigmaPx},
                    {"unmeasured_stretches", ms.unmeasuredRuns}};
    extras.unmeasured = &stage.frame.unmeasured;
    const std::string json = io::formatVeinsJson(veins, t, extras);
    const stereo::TubeMesh mesh = stereo::buildTubeMesh(
        veins, {}, [](const stereo::VeinSample& s) { return render::depthColour(s.depthMm); });
    const std::string ply =
        io::formatMeshPly(mesh, options.plyFormat, "veinlight vein tubes, left camera frame, mm");
    for (const fs::path& dir : dirs) {
        out.add(dir, "veins.json", json);
        out.addPng(dir, "left_mask.png", stage.leftResult.mask);
        out.addPng(dir, "right_mask.png", rightResult.mask);
        out.add(dir, "veins_mesh.ply", ply);
        if (drawn)
            out.addPng(dir, "projector.png", stage.projectorFrame);
    }
    if (stage.projector && !drawn)
        summary.warnings.push_back("frame " + std::to_string(pair.frame) +
                                   ": no veins found: projector.png not written");
    std::string where;
    for (const fs::path& dir : dirs) {
        const fs::path rel = dir.lexically_relative(options.out);
        where += (where.empty() ? "" : ", ") + (rel == "." ? std::string() : rel.string() + "/") +
                 "veins.json";
    }
    char line[320];
    std::snprintf(line, sizeof line,
                  ": frame %d, %zu veins, %.0f mm of centreline%s; segmentation %.0f ms%s, "
                  "matching %.1f ms, reconstruction %.1f ms, rendering %.1f ms",
                  pair.frame, veins.veins.size(), veins.totalLengthMm(),
                  veins.hasDepth ? ", with depth" : "", segmentationMs,
                  stage.left.hasShading() ? " (the skin scan's shading divided out)" : "",
                  t.matchingMs, t.reconstructionMs, drawn ? t.renderingMs : 0.0);
    summary.lines.push_back(where + line);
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
    if (args.has("frame") && args.has("all"))
        return Error::badInput("--frame and --all: give one of them");
    if (args.has("frame")) {
        auto n = args.getInt("frame", 0, 0, 9999);
        if (!n)
            return n.error();
        o.frame = *n;
    }
    o.all = args.has("all");
    if (const auto path = args.get("config")) {
        const config::LoadReport report = config::loadConfig(*path);
        if (!report.ok())
            return Error::badInput(report.errors.front());
        o.skin = report.config.structuredLight;
        o.segmentation = report.config.segmentation;
        o.stereo = report.config.stereo;
        o.pipeline = report.config.pipeline;
    }
    return o;
}

// The NIR pairs asked for, loaded and checked against calib.yaml (before any work).
Expected<std::vector<NirPair>> loadPairs(const io::Capture& capture, const ProcessOptions& o) {
    std::vector<int> frames;
    if (o.all) {
        frames = capture.nirFrames;
    } else if (o.frame) {
        if (std::find(capture.nirFrames.begin(), capture.nirFrames.end(), *o.frame) ==
            capture.nirFrames.end())
            return Error::badInput(capture.nirPath(io::View::Left, *o.frame).string() +
                                   ": missing (--frame " + std::to_string(*o.frame) + ")");
        frames.push_back(*o.frame);
    } else {
        frames.push_back(capture.nirFrames.front());
    }
    std::vector<NirPair> pairs;
    for (const int f : frames) {
        NirPair p;
        p.frame = f;
        auto l = io::loadNir(capture, io::View::Left, f);
        if (!l)
            return l.error();
        auto r = io::loadNir(capture, io::View::Right, f);
        if (!r)
            return r.error();
        p.left = *l;
        p.right = *r;
        pairs.push_back(std::move(p));
    }
    return pairs;
}

Status run(const ProcessOptions& options, Summary& summary) {
    auto capture = io::openCapture(options.capture);
    if (!capture)
        return capture.error();
    const bool nir = !capture->nirFrames.empty();
    if ((options.frame || options.all) && !nir)
        return Error::badInput((options.capture / "nir").string() +
                               ": missing (--frame / --all need NIR frames)");
    // Check every input before computing anything.
    std::vector<NirPair> pairs;
    geometry::Rig rig;
    if (nir) {
        auto r = capture->calib.rig((capture->root / "calib.yaml").string());
        if (!r)
            return r.error();
        rig = *r;
        auto loaded = loadPairs(*capture, options);
        if (!loaded)
            return loaded.error();
        pairs = std::move(*loaded);
    }
    PendingOutputs out;
    std::shared_ptr<const sl::SkinModel> skin;
    bool calibrationHolds = true; // or not checked
    if (capture->gray)
        if (auto s = addSkinOutputs(*capture, options, out, summary, skin, calibrationHolds); !s)
            return s;
    if (nir) {
        VeinStage stage(options.segmentation, options.pipeline.threads);
        stage.rig = rig;
        stage.reconstructor = std::make_unique<stereo::VeinReconstructor>(rig, options.stereo);
        stage.reconstructor->setSkin(skin);
        // As the daemon: a scan the calibration contradicts measured a wrong relief.
        if (skin && options.segmentation.skinShading && calibrationHolds)
            setSkinShading(*skin, rig, options.segmentation, stage, summary);
        if (rig.hasProjector()) {
            auto p = render::VeinProjector::create(rig);
            if (!p)
                return p.error().in((capture->root / "calib.yaml").string());
            stage.projector.emplace(std::move(*p));
        } else {
            summary.warnings.push_back((capture->root / "calib.yaml").string() +
                                       ": no projector nodes (proj_K, proj_dist, proj_size, "
                                       "proj_R, proj_T): projector.png not written");
        }
        for (size_t i = 0; i < pairs.size(); ++i) {
            std::vector<fs::path> dirs;
            if (i == 0)
                dirs.push_back(options.out);
            if (options.all) {
                char dir[32];
                std::snprintf(dir, sizeof dir, "%04d", pairs[i].frame);
                dirs.push_back(options.out / "frames" / dir);
            }
            if (auto s = addVeinOutputs(stage, pairs[i], options, dirs, out, summary); !s)
                return s;
        }
    }
    return out.write();
}

} // namespace

int runProcess(int argc, char** argv) {
    ArgParser parser(
        "veinlight process CAPTURE --out OUT [--frame N | --all] [--config FILE] [--ascii]",
        "Runs the pipeline on a capture directory (shared/spec/capture-format.md) and writes\n"
        "its results to OUT:\n"
        "  skin.ply                 the skin point cloud (left camera frame, mm), from gray/\n"
        "  veins.json               3D vein centrelines with radius_mm and, with gray/, depth_mm\n"
        "  left_mask.png, right_mask.png   the vein segmentation of each view\n"
        "  veins_mesh.ply           the veins as tubes, coloured by depth\n"
        "  projector.png            the frame the projector would show (needs the projector\n"
        "                           nodes in calib.yaml; without them: a warning)\n"
        "The vein outputs are for the first NIR frame, frame N with --frame, or every frame\n"
        "with --all (in OUT/frames/NNNN/, the first also in OUT/). All outputs appear together\n"
        "or, on any error, none does.");
    parser.positional("CAPTURE", "the capture directory")
        .option("out", "the folder for the results (created if missing)")
        .option("frame", "the NIR frame to process (its index in nir/left_NNNN.png)")
        .flag("all", "process every NIR frame")
        .option("config",
                "a veinlight.toml whose [segmentation] and [structured_light] sections to use")
        .flag("ascii", "write the PLY files as ASCII instead of binary_little_endian");
    int status = 0;
    const auto args = parseCommandArgs(parser, "process", argc, argv, status);
    if (!args)
        return status;
    auto options = parseOptions(*args);
    if (!options)
        return fail("process", options.error());
    Summary summary;
    const Status s = run(*options, summary);
    if (!s)
        return fail("process", s.error());
    for (const auto& w : summary.warnings)
        std::fprintf(stderr, "veinlight process: warning: %s\n", w.c_str());
    for (const auto& line : summary.lines)
        std::printf("%s/%s\n", options->out.string().c_str(), line.c_str());
    return 0;
}

} // namespace vl::cli
