// calibrate_projector.cpp - `veinlight calibrate projector CALIB --out FILE`: the projector
// through the calibrated left camera, from a calibration capture (spec layout). Camera nodes in
// CALIB/calib.yaml are kept; the missing ones are calibrated from the poses' board images first.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/cli/arg_parser.h"
#include "daemon/cli/calibrate_support.h"
#include "daemon/cli/commands.h"
#include "hal/io/calib_file.h"
#include "hal/io/calibration_capture.h"
#include "pipeline/calibration/corner_detector.h"
#include "pipeline/calibration/projector_calibration.h"
#include "pipeline/calibration/projector_corners.h"
#include "pipeline/calibration/stereo_calibration.h"
#include "pipeline/structured_light/gray_code_decoder.h"

namespace vl::cli {

namespace {

constexpr const char* kName = "calibrate projector";
using io::View;

// The cameras: kept from calib.yaml where present, calibrated from the board images where not.
struct Cameras {
    geometry::Rig rig;
    bool calibrated = false; // some camera node was missing and was calibrated here
    double rmsLeft = -1, rmsRight = -1, rmsStereo = -1, epipolar = -1;
    int pairsUsed = 0;
};

Expected<Cameras> cameras(const io::CalibrationCapture& capture,
                          std::span<const calibration::StereoView> views,
                          const calibration::StereoCalibrationParams& params) {
    const io::CalibFile& calib = capture.calib;
    Cameras out;
    if (calib.left && calib.right && calib.leftToRight) {
        out.rig.left = *calib.left;
        out.rig.right = *calib.right;
        out.rig.leftToRight = *calib.leftToRight;
        std::printf("cameras: kept from %s\n", (capture.root / "calib.yaml").string().c_str());
        return out;
    }
    out.calibrated = true;
    if (!calib.left && !calib.right) {
        auto cal = calibration::calibrateStereo(views, capture.board, capture.leftSize(),
                                                capture.rightSize(), params);
        if (!cal)
            return cal.error();
        calibrate::printStereoReport(*cal, views);
        calibrate::printCamera("left camera", cal->rig.left, cal->left.rmsPx,
                               static_cast<int>(cal->left.used.size()));
        calibrate::printCamera("right camera", cal->rig.right, cal->right.rmsPx,
                               static_cast<int>(cal->right.used.size()));
        out.rig = cal->rig;
        out.rmsLeft = cal->left.rmsPx;
        out.rmsRight = cal->right.rmsPx;
        out.rmsStereo = cal->rmsPx;
        out.epipolar = cal->epipolar.mean;
        out.pairsUsed = cal->pairsUsed;
    } else {
        // One camera kept: the other alone, then the pair with both intrinsics fixed.
        for (View v : {View::Left, View::Right}) {
            const auto& kept = v == View::Left ? calib.left : calib.right;
            geometry::CameraModel& cam = v == View::Left ? out.rig.left : out.rig.right;
            if (kept) {
                cam = *kept;
                continue;
            }
            std::vector<calibration::BoardView> boards;
            for (const auto& sv : views)
                if (const auto& b = v == View::Left ? sv.left : sv.right)
                    boards.push_back(*b);
            auto cal = calibration::calibrateCamera(
                boards, capture.board, v == View::Left ? capture.leftSize() : capture.rightSize(),
                params.camera);
            if (!cal)
                return cal.error().in(std::string(io::viewName(v)) + " camera");
            cam = cal->camera;
            (v == View::Left ? out.rmsLeft : out.rmsRight) = cal->rmsPx;
            calibrate::printCamera(v == View::Left ? "left camera" : "right camera", cam,
                                   cal->rmsPx, static_cast<int>(cal->used.size()));
        }
    }
    if (!calib.leftToRight || !calib.left || !calib.right) {
        if (calib.left || calib.right) {
            auto ext = calibration::calibrateStereoExtrinsics(views, capture.board, out.rig.left,
                                                              out.rig.right, params);
            if (!ext)
                return ext.error();
            out.rig.leftToRight = ext->leftToRight;
            out.rmsStereo = ext->rmsPx;
            out.epipolar = ext->epipolar.mean;
            out.pairsUsed = ext->pairsUsed;
        }
    } else {
        out.rig.leftToRight = *calib.leftToRight;
    }
    std::printf("pair: rms %s px over %d pairs; baseline %.3f mm; epipolar error mean %s px\n",
                calibrate::px(out.rmsStereo).c_str(), out.pairsUsed, out.rig.baselineMm(),
                calibrate::px(out.epipolar).c_str());
    return out;
}

double rotationDeg(const cv::Matx33d& R) {
    return std::acos(std::clamp((cv::trace(R) - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / CV_PI;
}

} // namespace

int runCalibrateProjector(int argc, char** argv) {
    ArgParser parser(
        "veinlight calibrate projector CALIB --out FILE [--model standard|rational] [--keep-all] "
        "[--json]",
        "Calibrates the projector through the calibrated left camera from a calibration capture\n"
        "(shared/spec/capture-format.md): the board's corners in each pose's left.png, their\n"
        "projector coordinates from the decoded Gray codes around each corner (local\n"
        "homographies, Moreno & Taubin 2012), then the projector's intrinsics, distortion and\n"
        "pose relative to the left camera. Camera nodes in CALIB/calib.yaml are kept; missing\n"
        "ones are calibrated from the board images first. Writes a complete calib.yaml to FILE,\n"
        "only on success.");
    parser.positional("CALIB", "the calibration capture folder")
        .option("out", "calib.yaml to write")
        .option("model", "distortion model of what is calibrated: standard (default) or rational")
        .flag("keep-all", "no outlier rejection of camera views")
        .flag("json", "end the output with one JSON line of the figures");
    int status = 0;
    const auto args = parseCommandArgs(parser, kName, argc, argv, status);
    if (!args)
        return status;
    if (!args->get("out"))
        return fail(kName, Error::badInput("missing --out (see --help)"));
    const auto model = calibration::parseModel(args->get("model", "standard"));
    if (!model)
        return fail(kName, Error::badInput("--model: \"" + args->get("model", "") +
                                           "\" is not standard or rational"));
    const std::filesystem::path out = *args->get("out");
    if (auto s = calibrate::checkOutputPath(out); !s)
        return fail(kName, s.error());
    auto capture = io::openCalibrationCapture(args->positionals()[0]);
    if (!capture)
        return fail(kName, capture.error());

    // The boards under white light.
    std::vector<calibration::StereoView> views;
    std::vector<calibration::DetectedCorners> leftCorners(capture->poses.size());
    for (size_t i = 0; i < capture->poses.size(); ++i) {
        const io::CalibrationPose& pose = capture->poses[i];
        calibration::StereoView sv;
        for (View v : {View::Left, View::Right}) {
            auto image = io::loadPoseImage(*capture, pose, v);
            if (!image)
                return fail(kName, image.error());
            auto corners = calibration::detectChessboard(*image, capture->board);
            if (!corners) {
                calibrate::warn(pose.imagePath(v).string() + ": board not found, view skipped");
                continue;
            }
            calibration::BoardView bv{pose.name() + "/" + io::viewName(v) + ".png",
                                      corners->corners, image->size()};
            if (v == View::Left) {
                leftCorners[i] = *corners;
                sv.left = std::move(bv);
            } else {
                sv.right = std::move(bv);
            }
        }
        views.push_back(std::move(sv));
    }
    calibration::StereoCalibrationParams cameraParams;
    cameraParams.camera.model = *model;
    if (args->has("keep-all"))
        cameraParams.camera.outlierFactor = std::numeric_limits<double>::infinity();
    auto cams = cameras(*capture, views, cameraParams);
    if (!cams)
        return fail(kName, cams.error());

    // The projector coordinates of the left camera's corners, pose by pose.
    std::vector<calibration::ProjectorView> projViews;
    std::vector<int> decodedCount;
    for (size_t i = 0; i < capture->poses.size(); ++i) {
        const io::CalibrationPose& pose = capture->poses[i];
        if (!views[i].left)
            continue;
        auto images = io::loadPoseGray(*capture, pose, View::Left);
        if (!images)
            return fail(kName, images.error());
        structured_light::GrayCodeDecoder decoder(pose.gray, structured_light::DecoderParams{});
        structured_light::DecodedView decoded;
        if (auto s = decoder.decode(*images, decoded); !s)
            return fail(kName, s.error().in((pose.dir / "gray").string()));
        const auto corners = calibration::findProjectorCorners(decoded, leftCorners[i].corners,
                                                               leftCorners[i].minSpacingPx);
        calibration::ProjectorView pv;
        pv.name = pose.name();
        pv.cameraCorners = leftCorners[i].corners;
        int n = 0;
        for (const auto& c : corners) {
            pv.projectorCorners.push_back(c.projector);
            n += c.projector ? 1 : 0;
        }
        decodedCount.push_back(n);
        projViews.push_back(std::move(pv));
    }
    calibration::ProjectorCalibrationParams projParams;
    projParams.model = *model;
    auto proj = calibration::calibrateProjector(cams->rig.left, capture->projectorSize(),
                                                capture->board, projViews, projParams);
    if (!proj)
        return fail(kName, proj.error());

    std::printf("%-10s %9s %12s  %s\n", "pose", "decoded", "projector px", "");
    for (size_t k = 0; k < projViews.size(); ++k) {
        const calibration::ViewReport& r = proj->views[k];
        std::printf("%-10s %4d/%-4d %12s  %s\n", r.name.c_str(), decodedCount[k],
                    capture->board.cornerCount(), r.used ? calibrate::px(r.rmsPx).c_str() : "-",
                    r.note.c_str());
    }
    const geometry::CameraModel& P = proj->projector;
    std::printf("projector: rms %s px, median %s px, max %s px over %d corners of %d poses "
                "(%d corners not decoded, %d left out); camera rms %s px\n",
                calibrate::px(proj->projectorRmsPx).c_str(),
                calibrate::px(proj->projectorErrors.median).c_str(),
                calibrate::px(proj->projectorErrors.max).c_str(), proj->cornersUsed,
                proj->viewsUsed, proj->cornersNotDecoded, proj->cornersLeftOut,
                calibrate::px(proj->cameraErrors.rms).c_str());
    std::printf("projector: fx %.3f +- %.3f fy %.3f +- %.3f cx %.3f +- %.3f cy %.3f +- %.3f; %s\n",
                P.fx(), proj->projectorStd[0], P.fy(), proj->projectorStd[1], P.K(0, 2),
                proj->projectorStd[2], P.K(1, 2), proj->projectorStd[3],
                calibrate::describeModel(P).c_str());
    const cv::Vec3d c = proj->leftToProjector.centre();
    std::printf("projector: centre (%.2f, %.2f, %.2f) mm in the left camera frame, rotated "
                "%.3f deg from it\n",
                c[0], c[1], c[2], rotationDeg(proj->leftToProjector.R));

    io::CalibFile file;
    file.left = cams->rig.left;
    file.right = cams->rig.right;
    file.leftToRight = cams->rig.leftToRight;
    file.projector = proj->projector;
    file.leftToProjector = proj->leftToProjector;
    if (auto s = io::writeCalibFile(out, file); !s)
        return fail(kName, s.error());
    std::printf("wrote %s\n", out.string().c_str());
    if (args->has("json")) {
        nlohmann::ordered_json j = {{"rms_projector", proj->projectorRmsPx},
                                    {"median_projector_px", proj->projectorErrors.median},
                                    {"rms_camera", proj->cameraErrors.rms},
                                    {"poses_used", proj->viewsUsed},
                                    {"cameras_calibrated", cams->calibrated}};
        if (cams->calibrated) {
            j["rms_left"] = cams->rmsLeft;
            j["rms_right"] = cams->rmsRight;
            j["rms_stereo"] = cams->rmsStereo;
            j["epipolar_px"] = cams->epipolar;
        }
        std::printf("%s\n", j.dump().c_str());
    }
    return 0;
}

} // namespace vl::cli
