// calibrate_check.cpp - `veinlight calibrate check CAPTURE`: whether a calibration still holds,
// measured on a fresh Gray-code scan (capture layout of the spec, gray/ with the left view and
// preferably the right). For the engineer after the device was moved or shipped.
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/cli/arg_parser.h"
#include "daemon/cli/calibrate_support.h"
#include "daemon/cli/commands.h"
#include "hal/io/calib_file.h"
#include "hal/io/capture_dir.h"
#include "pipeline/calibration/calibration_check.h"
#include "pipeline/structured_light/gray_code_decoder.h"

namespace vl::cli {

namespace {
constexpr const char* kName = "calibrate check";

// The JSON key of a measure.
const char* jsonKey(calibration::CheckMeasureKind kind) {
    switch (kind) {
    case calibration::CheckMeasureKind::EpipolarLeftRight:
        return "epipolar_px";
    case calibration::CheckMeasureKind::EpipolarLeftProjector:
        return "projector_epipolar_px";
    case calibration::CheckMeasureKind::ProjectorReprojection:
        return "projector_reprojection_px";
    case calibration::CheckMeasureKind::PlaneFlatness:
        return "plane_rms_mm";
    }
    return "?";
}
} // namespace

int runCalibrateCheck(int argc, char** argv) {
    ArgParser parser(
        "veinlight calibrate check CAPTURE [--calib FILE] [--per-scan] [--max-epipolar PX] "
        "[--max-projector PX] [--max-plane MM] [--json]",
        "Checks a calibration against a fresh Gray-code scan (CAPTURE/gray/, the left view and\n"
        "preferably the right; a flat target under the device adds the flatness test). Prints\n"
        "the epipolar errors of the matched points, the projector reprojection of the\n"
        "triangulated points and the scanned plane's flatness, and whether the calibration\n"
        "holds. Exit status 0: it holds; 1: it does not (recalibrate); 2: bad input.");
    parser.positional("CAPTURE", "capture folder with gray/ (and calib.yaml)")
        .option("calib", "calibration to check (default CAPTURE/calib.yaml)")
        .flag("per-scan",
              "the daemon's check on every skin scan: limits on the medians (defaults 1.0 and "
              "1.5 px, as pipeline.calibration_max_*), every 2nd pixel, grid step 16 - its "
              "verdict on a hand's scan (e.g. state_dir/last-scan)")
        .option("max-epipolar", "limit on the left-right epipolar RMS (median with --per-scan), "
                                "px (default 0.5; 1.0)")
        .option(
            "max-projector",
            "limit on the projector epipolar and reprojection RMS (medians), px (default 1.0; 1.5)")
        .option("max-plane", "limit on the plane's flatness RMS, mm (default 0.3)")
        .flag("json", "end the output with one JSON line of the figures");
    int status = 0;
    const auto args = parseCommandArgs(parser, kName, argc, argv, status);
    if (!args)
        return status;
    calibration::CalibrationCheckParams params = args->has("per-scan")
                                                     ? calibration::perScanCheckParams()
                                                     : calibration::CalibrationCheckParams{};
    auto epi = args->getDouble("max-epipolar", params.maxEpipolarPx, 1e-6, 1e3);
    auto proj = args->getDouble("max-projector", params.maxProjectorReprojectionPx, 1e-6, 1e3);
    auto plane = args->getDouble("max-plane", params.maxPlaneRmsMm, 1e-6, 1e3);
    for (const auto* v : {&epi, &proj, &plane})
        if (!*v)
            return fail(kName, v->error());
    params.maxEpipolarPx = *epi;
    params.maxProjectorEpipolarPx = *proj;
    params.maxProjectorReprojectionPx = *proj;
    params.maxPlaneRmsMm = *plane;

    const std::filesystem::path root = args->positionals()[0];
    auto capture = io::openCapture(root);
    if (!capture)
        return fail(kName, capture.error());
    if (!capture->gray || !capture->hasGrayView(io::View::Left))
        return fail(kName, Error::badInput((root / "gray").string() +
                                           ": no left Gray-code set; the check needs a scan"));
    const std::filesystem::path calibPath =
        args->get("calib").value_or((root / "calib.yaml").string());
    auto rig = io::readRig(calibPath);
    if (!rig)
        return fail(kName, rig.error());
    if (!rig->hasProjector())
        return fail(kName, Error::badInput(calibPath.string() +
                                           ": no projector nodes (proj_K, proj_dist, proj_R, "
                                           "proj_T): calibrate the projector first"));

    structured_light::GrayCodeDecoder decoder(*capture->gray, structured_light::DecoderParams{});
    structured_light::DecodedView left, right;
    for (io::View v : {io::View::Left, io::View::Right}) {
        if (!capture->hasGrayView(v))
            continue;
        auto images = io::loadGray(*capture, v);
        if (!images)
            return fail(kName, images.error());
        const cv::Size expected = v == io::View::Left ? rig->left.size : rig->right.size;
        if (images->front().size() != expected)
            return fail(kName,
                        Error::badInput(capture->grayPath(v, capture->gray->patternAt(0)).string() +
                                        ": image size differs from the calibrated " +
                                        io::viewName(v) + " camera's"));
        if (auto s = decoder.decode(*images, v == io::View::Left ? left : right); !s)
            return fail(kName, s.error().in((root / "gray").string()));
    }
    if (capture->gray->projectorSize() != rig->projector->size)
        return fail(kName, Error::badInput((root / "gray/patterns.yaml").string() +
                                           ": proj_size differs from the calibrated "
                                           "projector's"));

    auto check = calibration::checkCalibration(*rig, left, right, params);
    if (!check)
        return fail(kName, check.error());
    std::printf("calibration %s against %s: %d of %d projector points found in the left view, "
                "%d in both\n",
                calibPath.string().c_str(), root.string().c_str(), check->leftMatches,
                check->gridPoints, check->stereoMatches);
    const char* on = params.statistic == calibration::CheckStatistic::Median ? "median" : "rms";
    for (const auto& m : check->measures)
        std::printf("  %-44s rms %8.4f  median %8.4f  max %8.4f %s  (limit %.3f on the %s)  %s\n",
                    m.name(), m.stats.rms, m.stats.median, m.stats.max, m.unit(), m.limit, on,
                    m.holds() ? "ok" : "TOO HIGH");
    if (!check->sceneIsPlane)
        std::printf("  (the scene is not a plane: %.0f %% of the points within %.1f mm of the "
                    "best one; flatness not tested)\n",
                    100.0 * check->planeShare, params.planeInlierMm);
    if (check->holds)
        std::printf("the calibration HOLDS\n");
    else
        std::printf("the calibration DOES NOT HOLD: recalibrate (veinlight calibrate cameras / "
                    "projector)\n");
    if (args->has("json")) {
        nlohmann::ordered_json j = {{"holds", check->holds},
                                    {"matches", check->leftMatches},
                                    {"stereo_matches", check->stereoMatches}};
        for (const auto& m : check->measures)
            j[jsonKey(m.kind)] = m.value(); // the statistic the limit is on
        std::printf("%s\n", j.dump().c_str());
    }
    if (!check->holds) {
        std::fprintf(stderr, "veinlight %s: the calibration does not hold: %s\n", kName,
                     check->reasonsLine().c_str());
        return 1;
    }
    return 0;
}

} // namespace vl::cli
