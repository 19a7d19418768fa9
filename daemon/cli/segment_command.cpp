// segment_command.cpp - `veinlight segment`: the vein segmentation of one image, for checking
// the stage on real or simulated frames and for scoring it on public data sets.
//
// Everything the command could reject is checked before anything is computed or written:
// a bad option, config key, image, channel or FOV mask is one line and exit status 2, and the
// outputs (mask, soft map, centrelines) appear together or not at all (io::OutputSet).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "daemon/cli/arg_parser.h"
#include "daemon/cli/commands.h"
#include "daemon/config/config_loader.h"
#include "hal/io/atomic_file.h"
#include "hal/io/capture_dir.h"
#include "hal/io/classifier_file.h"
#include "pipeline/segmentation/gaussian_matched_filter.h"
#include "pipeline/segmentation/segmenter.h"
#include "pipeline/segmentation/vessel_classifier.h"

namespace vl::cli {

namespace {

namespace fs = std::filesystem;
using segmentation::CenterlineGraph;

constexpr const char* kName = "segment";

double round3(double v) {
    return std::round(v * 1000.0) / 1000.0;
}

std::string sizeText(cv::Size s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// An output path must name a file in an existing directory (checked before any work).
Status checkOutput(const std::string& option, const std::string& path) {
    if (path.empty())
        return Error::badInput("--" + option + ": empty path");
    const fs::path p(path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        return Error::badInput(path + ": directory " + dir.string() + " does not exist");
    if (fs::is_directory(p, ec))
        return Error::badInput(path + ": is a directory");
    return {};
}

// The channel the segmentation runs on: BGR images as read by OpenCV.
Expected<cv::Mat> selectChannel(const cv::Mat& image, const std::string& channel,
                                const std::string& file) {
    if (channel == "gray") {
        if (image.channels() == 1)
            return image;
        cv::Mat gray;
        cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
        return gray;
    }
    if (image.channels() != 3)
        return Error::badInput(file + ": has " + std::to_string(image.channels()) +
                               " channel(s); --channel " + channel + " needs a colour image");
    const int index = channel == "blue" ? 0 : (channel == "green" ? 1 : 2);
    cv::Mat one;
    cv::extractChannel(image, one, index);
    return one;
}

nlohmann::json graphJson(const CenterlineGraph& g, const segmentation::StageTimes* timing,
                         const std::string& method) {
    nlohmann::json j;
    j["units"] = "px";
    j["method"] = method;
    j["image_size"] = {g.imageSize.width, g.imageSize.height};
    nlohmann::json nodes = nlohmann::json::array();
    for (size_t i = 0; i < g.nodes.size(); ++i) {
        const auto& n = g.nodes[i];
        nodes.push_back({{"id", i},
                         {"x", round3(n.position.x)},
                         {"y", round3(n.position.y)},
                         {"kind", segmentation::nodeKindName(n.kind)},
                         {"degree", n.degree}});
    }
    j["nodes"] = nodes;
    nlohmann::json branches = nlohmann::json::array();
    for (size_t i = 0; i < g.branches.size(); ++i) {
        const auto& b = g.branches[i];
        nlohmann::json pts = nlohmann::json::array(), tan = nlohmann::json::array();
        nlohmann::json width = nlohmann::json::array(), strength = nlohmann::json::array();
        nlohmann::json contrast = nlohmann::json::array();
        for (const auto& p : g.pointsOf(b)) {
            pts.push_back({round3(p.position.x), round3(p.position.y)});
            tan.push_back({round3(p.tangent.x), round3(p.tangent.y)});
            width.push_back(round3(p.width));
            strength.push_back(round3(p.strength));
            contrast.push_back(round3(p.contrast));
        }
        branches.push_back({{"id", i},
                            {"start_node", b.startNode},
                            {"end_node", b.endNode},
                            {"length", round3(b.length)},
                            {"mean_width", round3(b.meanWidth)},
                            {"faint", b.faint},
                            {"points", pts},
                            {"tangents", tan},
                            {"widths", width},
                            {"strength", strength},
                            {"contrast", contrast}});
    }
    j["branches"] = branches;
    if (timing) {
        nlohmann::json t;
        for (size_t k = 0; k < timing->ms.size(); ++k)
            t[segmentation::stageName(static_cast<segmentation::Stage>(k))] = round3(timing->ms[k]);
        t["total"] = round3(timing->totalMs);
        j["timing_ms"] = t;
    }
    return j;
}

// The classifier the config's [classifier] model names (a relative path is relative to the
// config file's folder); none when it names none.
Expected<std::optional<segmentation::VesselClassifier>> loadClassifier(const std::string& model,
                                                                       const fs::path& configFile) {
    if (model.empty())
        return std::optional<segmentation::VesselClassifier>{};
    fs::path path = model;
    if (path.is_relative())
        path = configFile.parent_path() / path;
    auto m = io::readClassifierModel(path);
    if (!m)
        return Error::badInput("classifier.model: " + m.error().message);
    auto c = segmentation::VesselClassifier::create(std::move(*m));
    if (!c)
        return Error::badInput("classifier.model: " + path.string() + ": " + c.error().message);
    return std::optional<segmentation::VesselClassifier>(std::move(*c));
}

} // namespace

int runSegment(int argc, char** argv) {
    ArgParser parser(
        "veinlight segment IMAGE --out MASK.png [--prob PROB.png] [--fov FOV.png]\n"
        "       [--channel gray|green|red|blue] [--centerlines FILE.json] [--method ias|gmf]\n"
        "       [--config FILE]",
        "Segments the veins (or vessels) of one image: MASK is 0/255 at the input size, PROB a\n"
        "16-bit soft map (brighter = more vessel), FILE.json the centreline graph (branches with\n"
        "points, tangents and widths in pixels; nodes with their kind). A FOV mask limits the\n"
        "work and the output; without one the hand is found in the image (hand_mask).\n"
        "Parameters: the [segmentation] section of FILE (config/drive.toml for retinal images),\n"
        "read by the daemon's strict loader; the device defaults otherwise. When FILE's\n"
        "[classifier] names a model, MASK and PROB are the supervised classifier's on top of the\n"
        "IAS result (method ias only).");
    parser.positional("IMAGE", "8- or 16-bit PNG (grey or colour)")
        .option("out", "the vessel mask to write (PNG, 0/255)")
        .option("prob", "the soft vesselness map to write (16-bit PNG)")
        .option("fov", "field-of-view mask (non-zero = analyse), the image's size")
        .option("channel", "gray (default; colour is converted), green, red or blue")
        .option("centerlines", "the centreline graph to write (JSON)")
        .option("method", "ias (default, the IAS paper's method) or gmf (matched filter)")
        .option("config", "TOML file whose [segmentation] section sets the parameters");
    int status = 0;
    const auto args = parseCommandArgs(parser, kName, argc, argv, status);
    if (!args)
        return status;
    const auto out = args->get("out");
    if (!out)
        return fail(kName, Error::badInput("missing --out MASK.png"));
    const std::string channel = args->get("channel", "gray");
    if (channel != "gray" && channel != "green" && channel != "red" && channel != "blue")
        return fail(kName, Error::badInput("--channel: \"" + channel +
                                           "\" is not gray, green, red or blue"));
    const std::string method = args->get("method", "ias");
    if (method != "ias" && method != "gmf")
        return fail(kName, Error::badInput("--method: \"" + method + "\" is not ias or gmf"));
    const auto prob = args->get("prob");
    const auto lines = args->get("centerlines");
    using NamedPath = std::pair<const char*, const std::optional<std::string>*>;
    for (const NamedPath& o : {NamedPath{"out", &out}, {"prob", &prob}, {"centerlines", &lines}})
        if (*o.second)
            if (auto s = checkOutput(o.first, **o.second); !s)
                return fail(kName, s.error());

    segmentation::SegmentationParams params = config::Config{}.segmentation;
    std::optional<segmentation::VesselClassifier> classifier;
    if (const auto file = args->get("config")) {
        const auto report = config::loadConfig(*file);
        if (!report.ok())
            return fail(kName, Error::badInput(report.errors.front()));
        params = report.config.segmentation;
        if (method == "ias") {
            auto c = loadClassifier(report.config.classifier.model, *file);
            if (!c)
                return fail(kName, c.error());
            classifier = std::move(*c);
        }
    }

    const std::string imagePath = args->positionals().front();
    auto read = io::readImage(imagePath, /*allowColour=*/true);
    if (!read)
        return fail(kName, read.error());
    auto image = selectChannel(*read, channel, imagePath);
    if (!image)
        return fail(kName, image.error());
    cv::Mat fov;
    if (const auto fovPath = args->get("fov")) {
        auto f = io::readImage(*fovPath);
        if (!f)
            return fail(kName, f.error());
        if (f->size() != image->size())
            return fail(kName, Error::badInput(*fovPath + ": size " + sizeText(f->size()) +
                                               ", the image is " + sizeText(image->size())));
        fov = *f != 0; // 8-bit 0/255 whatever the depth
    }

    cv::Mat1b mask;
    cv::Mat1f soft;
    CenterlineGraph graph;
    segmentation::StageTimes timing;
    double classifierMs = 0;
    try {
        if (method == "gmf") {
            segmentation::GaussianMatchedFilter gmf;
            segmentation::GmfResult r;
            if (auto s = gmf.run(*image, fov, params, r); !s)
                return fail(kName, s.error());
            mask = r.mask;
            soft = r.response;
            graph.imageSize = image->size();
        } else {
            segmentation::Segmenter seg(params);
            segmentation::SegmentationResult r;
            if (auto s = seg.run(*image, fov, r, {true, prob.has_value() || classifier}); !s)
                return fail(kName, s.error().in(imagePath));
            mask = r.mask;
            soft = r.vesselness;
            if (classifier) {
                const auto start = std::chrono::steady_clock::now();
                const cv::Mat1b inside = fov.empty() ? cv::Mat1b(image->size(), 255) : fov;
                // Outputs of their own: soft and mask still share the IAS maps' pixels.
                cv::Mat1f probability;
                cv::Mat1b classified;
                if (auto s = classifier->run(*image, inside, r.vesselness, r.mask,
                                             params.darkVessels, probability, classified);
                    !s)
                    return fail(kName, s.error().in(imagePath));
                soft = probability;
                mask = classified;
                classifierMs = std::chrono::duration<double, std::milli>(
                                   std::chrono::steady_clock::now() - start)
                                   .count();
            }
            graph = std::move(r.graph);
            timing = r.timing;
        }
    } catch (const cv::Exception& e) {
        return fail(kName, Error::failed(imagePath + ": " + e.err));
    }

    io::OutputSet outputs(fs::current_path());
    if (auto s = outputs.addPng(*out, mask); !s)
        return fail(kName, s.error());
    if (prob) {
        cv::Mat probImage;
        soft.convertTo(probImage, CV_16U, 65535.0);
        if (auto s = outputs.addPng(*prob, probImage); !s)
            return fail(kName, s.error());
    }
    if (lines) {
        const auto j = graphJson(graph, method == "ias" ? &timing : nullptr, method);
        if (auto s = outputs.add(*lines, j.dump(1) + "\n"); !s)
            return fail(kName, s.error());
    }
    if (auto s = outputs.commit(); !s)
        return fail(kName, s.error());
    const double share = 100.0 * cv::countNonZero(mask) / static_cast<double>(mask.total());
    std::printf("%s: %s, vessels %.1f %% of the image, %zu branches, %zu nodes", kName,
                classifier ? "ias + classifier" : method.c_str(), share, graph.branches.size(),
                graph.nodes.size());
    if (method == "ias")
        std::printf(", %.1f ms", timing.totalMs);
    if (classifier)
        std::printf(" + classifier %.1f ms", classifierMs);
    std::printf("\n");
    return 0;
}

} // namespace vl::cli
