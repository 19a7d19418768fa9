// camera_calibration.cpp
#include "pipeline/calibration/camera_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include <opencv2/calib3d.hpp>

#include "pipeline/calibration/error_stats.h"

namespace vl::calibration {

namespace {

std::string sizeText(cv::Size s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height);
}

std::string pixels(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f px", v);
    return buf;
}

// Largest angle between the normals of two boards (board z axis in the camera frame).
double tiltSpreadDeg(const std::vector<cv::Vec3d>& rvecs) {
    std::vector<cv::Vec3d> normals;
    for (const cv::Vec3d& r : rvecs) {
        cv::Matx33d R;
        cv::Rodrigues(r, R);
        normals.emplace_back(R(0, 2), R(1, 2), R(2, 2));
    }
    double spread = 0.0;
    for (size_t i = 0; i < normals.size(); ++i)
        for (size_t j = i + 1; j < normals.size(); ++j) {
            const double c = std::clamp(std::abs(normals[i].dot(normals[j])), -1.0, 1.0);
            spread = std::max(spread, std::acos(c) * 180.0 / CV_PI);
        }
    return spread;
}

struct Fit {
    cv::Mat K, dist, stdIntrinsics, perViewErrors;
    std::vector<cv::Mat> rvecs, tvecs;
    double rms = 0.0;
};

// Calibrates on the used views, each with its used corners (mask).
Expected<Fit> fit(std::span<const BoardView> views, const std::vector<int>& use,
                  const std::vector<std::vector<uint8_t>>& masks, const Chessboard& board,
                  cv::Size imageSize, DistortionModel model) {
    const std::vector<cv::Point3f> object = board.objectPoints();
    std::vector<std::vector<cv::Point3f>> objectPoints(use.size());
    std::vector<std::vector<cv::Point2f>> imagePoints(use.size());
    for (size_t k = 0; k < use.size(); ++k) {
        const auto i = static_cast<size_t>(use[k]);
        for (size_t c = 0; c < object.size(); ++c)
            if (masks[i][c]) {
                objectPoints[k].push_back(object[c]);
                imagePoints[k].push_back(views[i].corners[c]);
            }
    }
    Fit f;
    cv::Mat stdExtrinsics;
    try {
        f.rms =
            cv::calibrateCamera(objectPoints, imagePoints, imageSize, f.K, f.dist, f.rvecs, f.tvecs,
                                f.stdIntrinsics, stdExtrinsics, f.perViewErrors, modelFlags(model));
    } catch (const cv::Exception& e) {
        return Error::badInput("views " + joinNames(views, use) +
                               ": calibration failed (degenerate poses?): " + e.err);
    }
    if (!std::isfinite(f.rms) || f.K.empty())
        return Error::badInput("views " + joinNames(views, use) +
                               ": calibration diverged (degenerate poses?)");
    return f;
}

} // namespace

std::string joinNames(std::span<const BoardView> views, std::span<const int> indices,
                      size_t limit) {
    std::string out;
    size_t n = 0;
    for (int i : indices) {
        if (n == limit) {
            out += ", ... (" + std::to_string(indices.size()) + " views)";
            break;
        }
        out += (n ? ", " : "") + views[static_cast<size_t>(i)].name;
        ++n;
    }
    return out;
}

Expected<CameraCalibration> calibrateCamera(std::span<const BoardView> views,
                                            const Chessboard& board, cv::Size imageSize,
                                            const CameraCalibrationParams& params) {
    if (auto s = board.validate(); !s)
        return s.error();
    if (imageSize.width <= 0 || imageSize.height <= 0)
        return Error::badInput("image size " + sizeText(imageSize) + " is not valid");
    for (const BoardView& v : views) {
        if (static_cast<int>(v.corners.size()) != board.cornerCount())
            return Error::badInput(v.name + ": " + std::to_string(v.corners.size()) +
                                   " corners, the board has " +
                                   std::to_string(board.cornerCount()));
        if (!v.imageSize.empty() && v.imageSize != imageSize)
            return Error::badInput(v.name + ": image size " + sizeText(v.imageSize) +
                                   ", the other views are " + sizeText(imageSize));
        for (const cv::Point2f& p : v.corners)
            if (!std::isfinite(p.x) || !std::isfinite(p.y))
                return Error::badInput(v.name + ": a corner is not a finite number");
    }
    const int minViews = std::max(3, params.minViews);
    if (static_cast<int>(views.size()) < minViews)
        return Error::badInput(std::to_string(views.size()) + " usable view" +
                               (views.size() == 1 ? "" : "s") + ", at least " +
                               std::to_string(minViews) + " needed");

    CameraCalibration out;
    out.views.resize(views.size());
    out.cornerMask.assign(views.size(),
                          std::vector<uint8_t>(static_cast<size_t>(board.cornerCount()), 1));
    std::vector<int> use;
    for (size_t i = 0; i < views.size(); ++i) {
        out.views[i].name = views[i].name;
        use.push_back(static_cast<int>(i));
    }

    Fit f;
    bool cornersChecked = false;
    for (;;) {
        auto r = fit(views, use, out.cornerMask, board, imageSize, params.model);
        if (!r)
            return r.error();
        f = std::move(*r);
        std::vector<double> errors(use.size());
        for (size_t k = 0; k < use.size(); ++k)
            errors[k] = f.perViewErrors.at<double>(static_cast<int>(k));
        const double limit =
            std::max(params.outlierMinPx, params.outlierFactor * ErrorStats::of(errors).median);
        const auto worst = std::max_element(errors.begin(), errors.end());
        if (*worst <= limit || static_cast<int>(use.size()) <= minViews) {
            // The views agree; now single corners far off the fit (a refinement window that
            // reached the board's edge or a reflection), once.
            if (cornersChecked || !std::isfinite(params.outlierFactor) ||
                !std::isfinite(params.cornerOutlierFactor))
                break;
            cornersChecked = true;
            const double cornerLimit =
                std::max(params.cornerOutlierMinPx, params.cornerOutlierFactor * f.rms);
            const std::vector<cv::Point3f> object = board.objectPoints();
            int dropped = 0;
            for (size_t k = 0; k < use.size(); ++k) {
                const auto i = static_cast<size_t>(use[k]);
                std::vector<cv::Point2f> projected;
                cv::projectPoints(object, f.rvecs[k], f.tvecs[k], f.K, f.dist, projected);
                for (size_t c = 0; c < object.size(); ++c)
                    if (out.cornerMask[i][c] &&
                        cv::norm(projected[c] - views[i].corners[c]) > cornerLimit) {
                        out.cornerMask[i][c] = 0;
                        ++dropped;
                    }
            }
            if (dropped == 0)
                break;
            out.cornersLeftOut = dropped;
            continue;
        }
        const size_t k = static_cast<size_t>(worst - errors.begin());
        ViewReport& rep = out.views[static_cast<size_t>(use[k])];
        rep.used = false;
        rep.rmsPx = *worst;
        rep.note = "outlier: " + pixels(*worst) + " > limit " + pixels(limit) + ", left out";
        use.erase(use.begin() + static_cast<long>(k));
    }

    for (size_t k = 0; k < use.size(); ++k) {
        out.views[static_cast<size_t>(use[k])].rmsPx =
            f.perViewErrors.at<double>(static_cast<int>(k));
        out.rvecs.emplace_back(f.rvecs[k]);
        out.tvecs.emplace_back(f.tvecs[k]);
    }
    out.used = use;
    out.rmsPx = f.rms;
    out.camera.K = cv::Matx33d(f.K);
    // OpenCV returns 14 coefficients when asked for 8; keep those of the model.
    const size_t n = params.model == DistortionModel::Rational ? 8 : 5;
    out.camera.dist.assign(f.dist.begin<double>(), f.dist.end<double>());
    out.camera.dist.resize(n, 0.0);
    out.camera.size = imageSize;
    for (int k = 0; k < 4; ++k)
        out.intrinsicStd[k] = f.stdIntrinsics.at<double>(k);
    out.tiltSpreadDeg = tiltSpreadDeg(out.rvecs);

    // Degenerate poses: refuse rather than return a focal length the data does not determine.
    const double focalStd = std::max(out.intrinsicStd[0], out.intrinsicStd[1]);
    if (out.tiltSpreadDeg < params.minTiltSpreadDeg || !std::isfinite(focalStd) ||
        focalStd > params.maxFocalRelativeStd * out.camera.fx()) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      ": degenerate poses: the boards' normals lie within %.1f deg of each other "
                      "and fx = %.1f +- %.1f px; tilt the board differently between views",
                      out.tiltSpreadDeg, out.camera.fx(), focalStd);
        return Error::badInput("views " + joinNames(views, use) + buf);
    }
    return out;
}

} // namespace vl::calibration
