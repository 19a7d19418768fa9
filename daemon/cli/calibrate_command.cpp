// calibrate_command.cpp - `veinlight calibrate cameras|projector|check`: the calibration a
// service engineer runs. This file holds the dispatch and `cameras`; the other two are in
// calibrate_projector.cpp and calibrate_check.cpp.
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/cli/arg_parser.h"
#include "daemon/cli/calibrate_support.h"
#include "daemon/cli/commands.h"
#include "hal/io/calib_file.h"
#include "pipeline/calibration/stereo_calibration.h"

namespace vl::cli {

int runCalibrateProjector(int argc, char** argv);
int runCalibrateCheck(int argc, char** argv);

namespace {

constexpr const char* kName = "calibrate cameras";

int runCameras(int argc, char** argv) {
    ArgParser parser(
        "veinlight calibrate cameras --left GLOB --right GLOB --board COLSxROWS --square MM "
        "--out FILE [--model standard|rational] [--keep-all] [--json]",
        "Calibrates both cameras and the pair from images of a chessboard: corners found and\n"
        "refined to sub-pixel precision, each camera calibrated (Zhang), then the pair. The i-th\n"
        "left image (sorted by name) pairs with the i-th right image. Views where the board is\n"
        "not found are skipped with a warning; views whose error is far above the others' are\n"
        "named and left out. Writes calib.yaml (left_*, right_*, R, T) to FILE, only on success.");
    parser.option("left", "left camera images, a shell pattern (quote it)")
        .option("right", "right camera images, a shell pattern")
        .option("board", "inner corners, columns x rows, e.g. 9x6")
        .option("square", "square size in millimetres (the unit of T)")
        .option("out", "calib.yaml to write")
        .option("model", "standard (k1 k2 p1 p2 k3, default) or rational (k1..k6 p1 p2)")
        .flag("keep-all", "use every view where the board is found (no outlier rejection)")
        .flag("json", "end the output with one JSON line of the figures");
    int status = 0;
    const auto args = parseCommandArgs(parser, kName, argc, argv, status);
    if (!args)
        return status;
    for (const char* required : {"left", "right", "board", "square", "out"})
        if (!args->get(required))
            return fail(kName,
                        Error::badInput(std::string("missing --") + required + " (see --help)"));
    auto square = args->getDouble("square", 0.0, 1e-9, 1e6);
    if (!square)
        return fail(kName, square.error());
    auto board = calibrate::parseBoard(*args->get("board"), *square);
    if (!board)
        return fail(kName, board.error());
    const auto model = calibration::parseModel(args->get("model", "standard"));
    if (!model)
        return fail(kName, Error::badInput("--model: \"" + args->get("model", "") +
                                           "\" is not standard or rational"));
    const std::filesystem::path out = *args->get("out");
    if (auto s = calibrate::checkOutputPath(out); !s)
        return fail(kName, s.error());
    auto leftFiles = calibrate::expandGlob("left", *args->get("left"));
    if (!leftFiles)
        return fail(kName, leftFiles.error());
    auto rightFiles = calibrate::expandGlob("right", *args->get("right"));
    if (!rightFiles)
        return fail(kName, rightFiles.error());
    if (leftFiles->size() != rightFiles->size())
        return fail(kName,
                    Error::badInput("--left matches " + std::to_string(leftFiles->size()) +
                                    " files and --right " + std::to_string(rightFiles->size()) +
                                    "; the images must come in pairs"));

    calibrate::ImageSet leftSet("left"), rightSet("right");
    std::vector<calibration::StereoView> views(leftFiles->size());
    for (size_t i = 0; i < views.size(); ++i) {
        auto l = leftSet.load((*leftFiles)[i]);
        if (!l)
            return fail(kName, l.error());
        auto r = rightSet.load((*rightFiles)[i]);
        if (!r)
            return fail(kName, r.error());
        views[i].left = calibrate::findBoard(*l, (*leftFiles)[i], *board);
        views[i].right = calibrate::findBoard(*r, (*rightFiles)[i], *board);
    }

    calibration::StereoCalibrationParams params;
    params.camera.model = *model;
    if (args->has("keep-all"))
        params.camera.outlierFactor = std::numeric_limits<double>::infinity();
    auto cal = calibration::calibrateStereo(views, *board, leftSet.size(), rightSet.size(), params);
    if (!cal)
        return fail(kName, cal.error());

    calibrate::printStereoReport(*cal, views);
    std::printf("(* = left out of that camera's calibration)\n");
    if (cal->left.cornersLeftOut + cal->right.cornersLeftOut > 0)
        std::printf("single corners far off the fit, left out: %d left, %d right\n",
                    cal->left.cornersLeftOut, cal->right.cornersLeftOut);
    calibrate::printCamera("left camera", cal->left.camera, cal->left.rmsPx,
                           static_cast<int>(cal->left.used.size()));
    calibrate::printCamera("right camera", cal->right.camera, cal->right.rmsPx,
                           static_cast<int>(cal->right.used.size()));
    std::printf("pair: rms %s px over %d pairs (intrinsics refined jointly); baseline %.3f mm; "
                "epipolar error mean %s px, rms %s, max %s\n",
                calibrate::px(cal->rmsPx).c_str(), cal->pairsUsed, cal->rig.baselineMm(),
                calibrate::px(cal->epipolar.mean).c_str(), calibrate::px(cal->epipolar.rms).c_str(),
                calibrate::px(cal->epipolar.max).c_str());

    io::CalibFile file;
    file.left = cal->rig.left;
    file.right = cal->rig.right;
    file.leftToRight = cal->rig.leftToRight;
    if (auto s = io::writeCalibFile(out, file); !s)
        return fail(kName, s.error());
    std::printf("wrote %s\n", out.string().c_str());
    if (args->has("json")) {
        // ordered_json: the keys in the order the spec lists them.
        const nlohmann::ordered_json j = {{"rms_left", cal->left.rmsPx},
                                          {"rms_right", cal->right.rmsPx},
                                          {"rms_stereo", cal->rmsPx},
                                          {"epipolar_px", cal->epipolar.mean},
                                          {"views_used", cal->pairsUsed}};
        std::printf("%s\n", j.dump().c_str());
    }
    return 0;
}

void printUsage(FILE* to) {
    std::fputs("usage: veinlight calibrate cameras|projector|check ...   (each with --help)\n\n"
               "  cameras     both cameras and the pair, from chessboard images\n"
               "  projector   the projector through the left camera, from a calibration capture\n"
               "  check       whether a calibration still holds, from a fresh capture\n",
               to);
}

} // namespace

int runCalibrate(int argc, char** argv) {
    if (argc < 2) {
        printUsage(stderr);
        return 2;
    }
    const std::string sub = argv[1];
    if (sub == "--help" || sub == "-h") {
        printUsage(stdout);
        return 0;
    }
    if (sub == "cameras")
        return runCameras(argc - 1, argv + 1);
    if (sub == "projector")
        return runCalibrateProjector(argc - 1, argv + 1);
    if (sub == "check")
        return runCalibrateCheck(argc - 1, argv + 1);
    std::fprintf(stderr, "veinlight calibrate: unknown subcommand \"%s\"\n", sub.c_str());
    printUsage(stderr);
    return 2;
}

} // namespace vl::cli
