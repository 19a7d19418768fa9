// projector_calibration.cpp
#include "pipeline/calibration/projector_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/calib3d.hpp>

#include "pipeline/calibration/procam_refinement.h"

namespace vl::calibration {

namespace {

std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

geometry::RigidTransform fromVectors(const cv::Mat& rvec, const cv::Mat& tvec) {
    cv::Matx33d R;
    cv::Rodrigues(rvec, R);
    return {R, cv::Vec3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2))};
}

// The rotation nearest (Frobenius) to the mean of rotations.
cv::Matx33d meanRotation(const std::vector<cv::Matx33d>& rotations) {
    cv::Matx33d sum = cv::Matx33d::zeros();
    for (const cv::Matx33d& R : rotations)
        sum += R;
    cv::Mat w, u, vt;
    cv::SVD::compute(cv::Mat(sum), w, u, vt);
    cv::Matx33d R(cv::Mat(u * vt));
    if (cv::determinant(R) < 0) {
        cv::Mat d = cv::Mat::eye(3, 3, CV_64F);
        d.at<double>(2, 2) = -1;
        R = cv::Matx33d(cv::Mat(u * d * vt));
    }
    return R;
}

double tiltSpread(const std::vector<ProcamPose>& poses) {
    double spread = 0.0;
    for (size_t i = 0; i < poses.size(); ++i)
        for (size_t j = i + 1; j < poses.size(); ++j) {
            const cv::Vec3d a(poses[i].boardToCamera.R(0, 2), poses[i].boardToCamera.R(1, 2),
                              poses[i].boardToCamera.R(2, 2));
            const cv::Vec3d b(poses[j].boardToCamera.R(0, 2), poses[j].boardToCamera.R(1, 2),
                              poses[j].boardToCamera.R(2, 2));
            spread = std::max(spread,
                              std::acos(std::clamp(std::abs(a.dot(b)), 0.0, 1.0)) * 180.0 / CV_PI);
        }
    return spread;
}

double rms(const std::vector<double>& e) {
    double s = 0.0;
    for (double v : e)
        s += v * v;
    return e.empty() ? 0.0 : std::sqrt(s / static_cast<double>(e.size()));
}

} // namespace

Expected<ProjectorCalibration> calibrateProjector(const geometry::CameraModel& camera,
                                                  cv::Size projectorSize, const Chessboard& board,
                                                  std::span<const ProjectorView> views,
                                                  const ProjectorCalibrationParams& params) {
    if (auto s = board.validate(); !s)
        return s.error();
    if (!camera.isValid())
        return Error::badInput("the left camera's calibration is not valid");
    if (projectorSize.width < 2 || projectorSize.height < 2)
        return Error::badInput("projector size is not valid");
    const std::vector<cv::Point3f> object = board.objectPoints();
    const auto minCorners = std::max<size_t>(
        6, static_cast<size_t>(std::ceil(params.minCornerShare * board.cornerCount())));

    ProjectorCalibration out;
    out.views.resize(views.size());
    std::vector<ProcamPose> poses;
    std::vector<int> poseView; // input index of each pose
    for (size_t i = 0; i < views.size(); ++i) {
        const ProjectorView& v = views[i];
        ViewReport& rep = out.views[i];
        rep.name = v.name;
        if (static_cast<int>(v.cameraCorners.size()) != board.cornerCount() ||
            v.projectorCorners.size() != v.cameraCorners.size())
            return Error::badInput(
                v.name + ": " + std::to_string(v.cameraCorners.size()) + " camera corners and " +
                std::to_string(v.projectorCorners.size()) + " projector corners, the board has " +
                std::to_string(board.cornerCount()));
        ProcamPose p;
        p.object = object;
        p.camera = v.cameraCorners;
        for (size_t k = 0; k < v.projectorCorners.size(); ++k)
            if (v.projectorCorners[k]) {
                p.projectorIndex.push_back(static_cast<int>(k));
                p.projector.push_back(*v.projectorCorners[k]);
            }
        if (p.projector.size() < minCorners) {
            rep.used = false;
            rep.note = "only " + std::to_string(p.projector.size()) + " of " +
                       std::to_string(board.cornerCount()) +
                       " corners decoded in the projector, left out";
            continue;
        }
        cv::Mat rvec, tvec;
        try {
            cv::solvePnP(object, p.camera, camera.K, camera.dist, rvec, tvec);
        } catch (const cv::Exception& e) {
            return Error::badInput(v.name + ": no board pose from the camera: " + e.err);
        }
        p.boardToCamera = fromVectors(rvec, tvec);
        poses.push_back(std::move(p));
        poseView.push_back(static_cast<int>(i));
    }
    const int minViews = std::max(3, params.minViews);
    if (static_cast<int>(poses.size()) < minViews)
        return Error::badInput(std::to_string(poses.size()) +
                               " pose(s) with enough corners decoded in the projector, at least " +
                               std::to_string(minViews) + " needed");

    // Start: the projector calibrated as a camera on its corners alone (Zhang), and the
    // camera -> projector pose averaged over the poses.
    ProcamFit fit;
    {
        std::vector<std::vector<cv::Point3f>> obj;
        std::vector<std::vector<cv::Point2f>> img;
        for (const ProcamPose& p : poses) {
            std::vector<cv::Point3f> o;
            for (int idx : p.projectorIndex)
                o.push_back(object[static_cast<size_t>(idx)]);
            obj.push_back(std::move(o));
            img.push_back(p.projector);
        }
        cv::Mat K, D;
        std::vector<cv::Mat> rvecs, tvecs;
        try {
            out.initialRmsPx = cv::calibrateCamera(obj, img, projectorSize, K, D, rvecs, tvecs,
                                                   modelFlags(params.model));
        } catch (const cv::Exception& e) {
            return Error::badInput("projector: calibration from the decoded corners failed "
                                   "(degenerate poses?): " +
                                   e.err);
        }
        fit.projector.K = cv::Matx33d(K);
        fit.projector.size = projectorSize;
        fit.projector.dist.assign(D.begin<double>(), D.end<double>());
        fit.projector.dist.resize(params.model == DistortionModel::Rational ? 8 : 5, 0.0);
        std::vector<cv::Matx33d> rotations;
        cv::Vec3d translation(0, 0, 0);
        for (size_t i = 0; i < poses.size(); ++i) {
            const geometry::RigidTransform boardToProjector = fromVectors(rvecs[i], tvecs[i]);
            const geometry::RigidTransform c2p =
                boardToProjector.after(poses[i].boardToCamera.inverse());
            rotations.push_back(c2p.R);
            translation += c2p.t;
        }
        fit.cameraToProjector.R = meanRotation(rotations);
        fit.cameraToProjector.t = translation / static_cast<double>(poses.size());
    }

    // Joint fit; then corners, then poses, far off the others are left out and the fit redone.
    std::vector<std::vector<double>> errors;
    for (;;) {
        try {
            refineProcam(camera, fit, poses, params.lm);
        } catch (const cv::Exception& e) {
            return Error::failed("projector: the joint fit failed: " + e.err);
        }
        errors.clear();
        std::vector<double> all;
        for (const ProcamPose& p : poses) {
            errors.push_back(projectorErrors(fit, p));
            all.insert(all.end(), errors.back().begin(), errors.back().end());
        }
        const double cornerLimit = std::max(
            params.cornerOutlierMinPx, params.cornerOutlierFactor * ErrorStats::of(all).median);
        bool dropped = false;
        for (size_t i = 0; i < poses.size(); ++i) {
            ProcamPose& p = poses[i];
            for (size_t k = errors[i].size(); k-- > 0;)
                if (errors[i][k] > cornerLimit && p.projector.size() > minCorners) {
                    p.projector.erase(p.projector.begin() + static_cast<long>(k));
                    p.projectorIndex.erase(p.projectorIndex.begin() + static_cast<long>(k));
                    ++out.cornersLeftOut;
                    dropped = true;
                }
        }
        if (dropped)
            continue;
        std::vector<double> viewRms;
        for (const auto& e : errors)
            viewRms.push_back(rms(e));
        const double viewLimit = std::max(
            params.viewOutlierMinPx, params.viewOutlierFactor * ErrorStats::of(viewRms).median);
        const auto worst = std::max_element(viewRms.begin(), viewRms.end());
        if (*worst > viewLimit && static_cast<int>(poses.size()) > minViews) {
            const auto k = static_cast<size_t>(worst - viewRms.begin());
            ViewReport& rep = out.views[static_cast<size_t>(poseView[k])];
            rep.used = false;
            rep.rmsPx = *worst;
            rep.note = "outlier: " + fixed(*worst, 3) + " px > limit " + fixed(viewLimit, 3) +
                       " px, left out";
            poses.erase(poses.begin() + static_cast<long>(k));
            poseView.erase(poseView.begin() + static_cast<long>(k));
            continue;
        }
        break;
    }

    std::vector<double> proj, cam;
    for (size_t i = 0; i < poses.size(); ++i) {
        out.views[static_cast<size_t>(poseView[i])].rmsPx = rms(errors[i]);
        proj.insert(proj.end(), errors[i].begin(), errors[i].end());
        const auto c = cameraErrors(camera, poses[i]);
        cam.insert(cam.end(), c.begin(), c.end());
        out.cornersNotDecoded += board.cornerCount() - static_cast<int>(poses[i].projector.size());
    }
    out.cornersNotDecoded -= out.cornersLeftOut;
    out.projector = fit.projector;
    out.leftToProjector = fit.cameraToProjector;
    out.projectorErrors = ErrorStats::of(proj);
    out.cameraErrors = ErrorStats::of(cam);
    out.projectorRmsPx = out.projectorErrors.rms;
    out.projectorStd = fit.projectorStd;
    out.viewsUsed = static_cast<int>(poses.size());
    out.cornersUsed = static_cast<int>(proj.size());
    out.tiltSpreadDeg = tiltSpread(poses);
    out.lm = fit.lm;

    const double focalStd = std::max(out.projectorStd[0], out.projectorStd[1]);
    if (out.tiltSpreadDeg < params.minTiltSpreadDeg || !std::isfinite(focalStd) ||
        focalStd > params.maxFocalRelativeStd * out.projector.fx()) {
        char buf[220];
        std::snprintf(buf, sizeof buf,
                      "projector: degenerate poses: the boards' normals lie within %.1f deg of "
                      "each other and fx = %.1f +- %.1f px; tilt the board differently between "
                      "poses",
                      out.tiltSpreadDeg, out.projector.fx(), focalStd);
        return Error::badInput(buf);
    }
    return out;
}

} // namespace vl::calibration
