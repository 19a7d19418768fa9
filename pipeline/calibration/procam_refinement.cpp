// procam_refinement.cpp - residuals and their Jacobian from OpenCV's projectPoints (which
// returns d(pixel)/d(rotation, translation, focal, centre, distortion)) and composeRT (the
// derivatives of the composed pose board -> camera -> projector).
#include "pipeline/calibration/procam_refinement.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <opencv2/calib3d.hpp>

namespace vl::calibration {

namespace {

cv::Vec3d rvecOf(const cv::Matx33d& R) {
    cv::Vec3d r;
    cv::Rodrigues(R, r);
    return r;
}

cv::Matx33d matrixOf(const cv::Vec3d& r) {
    cv::Matx33d R;
    cv::Rodrigues(r, R);
    return R;
}

struct Layout {
    int distCount = 5;
    int poses = 0;
    [[nodiscard]] int intrinsics() const { return 4 + distCount; }
    [[nodiscard]] int extrinsic() const { return intrinsics(); } // camera -> projector
    [[nodiscard]] int pose(int i) const { return intrinsics() + 6 + 6 * i; }
    [[nodiscard]] int size() const { return intrinsics() + 6 + 6 * poses; }
};

Eigen::VectorXd pack(const Layout& L, const ProcamFit& fit, std::span<const ProcamPose> poses) {
    Eigen::VectorXd x(L.size());
    x[0] = fit.projector.K(0, 0);
    x[1] = fit.projector.K(1, 1);
    x[2] = fit.projector.K(0, 2);
    x[3] = fit.projector.K(1, 2);
    for (int k = 0; k < L.distCount; ++k)
        x[4 + k] = fit.projector.dist[static_cast<size_t>(k)];
    const auto put = [&](int at, const geometry::RigidTransform& T) {
        const cv::Vec3d r = rvecOf(T.R);
        for (int k = 0; k < 3; ++k) {
            x[at + k] = r[k];
            x[at + 3 + k] = T.t[k];
        }
    };
    put(L.extrinsic(), fit.cameraToProjector);
    for (int i = 0; i < L.poses; ++i)
        put(L.pose(i), poses[static_cast<size_t>(i)].boardToCamera);
    return x;
}

void unpack(const Layout& L, const Eigen::VectorXd& x, ProcamFit& fit,
            std::span<ProcamPose> poses) {
    fit.projector.K = cv::Matx33d(x[0], 0, x[2], 0, x[1], x[3], 0, 0, 1);
    for (int k = 0; k < L.distCount; ++k)
        fit.projector.dist[static_cast<size_t>(k)] = x[4 + k];
    const auto get = [&](int at) {
        return geometry::RigidTransform{matrixOf({x[at], x[at + 1], x[at + 2]}),
                                        {x[at + 3], x[at + 4], x[at + 5]}};
    };
    fit.cameraToProjector = get(L.extrinsic());
    for (int i = 0; i < L.poses; ++i)
        poses[static_cast<size_t>(i)].boardToCamera = get(L.pose(i));
}

// Copies rows of an OpenCV Jacobian block (2N x cols, columns from `col`) times a 3x3 (or
// identity) into the Eigen Jacobian at (row, at).
void addBlock(Eigen::MatrixXd& J, int row, int at, const cv::Mat& jac, int col, int n,
              const cv::Mat* chain = nullptr) {
    for (int i = 0; i < 2 * n; ++i) {
        const double* jr = jac.ptr<double>(i) + col;
        for (int c = 0; c < 3; ++c) {
            double v = 0.0;
            if (chain)
                for (int k = 0; k < 3; ++k)
                    v += jr[k] * chain->at<double>(k, c);
            else
                v = jr[c];
            J(row + i, at + c) += v;
        }
    }
}

} // namespace

void refineProcam(const geometry::CameraModel& camera, ProcamFit& fit, std::span<ProcamPose> poses,
                  const LmOptions& options) {
    Layout L;
    L.distCount = static_cast<int>(fit.projector.dist.size());
    L.poses = static_cast<int>(poses.size());
    int rows = 0;
    for (const ProcamPose& p : poses)
        rows += 2 * static_cast<int>(p.camera.size() + p.projector.size());
    const cv::Mat Kc(camera.K), Dc(camera.dist, true);
    // Double-precision copies of the board points: projectPoints returns points of the object
    // points' depth, and the fit needs the residuals in double.
    std::vector<std::vector<cv::Point3d>> object(poses.size()), objectInProjector(poses.size());
    for (size_t i = 0; i < poses.size(); ++i) {
        for (const cv::Point3f& o : poses[i].object)
            object[i].emplace_back(o.x, o.y, o.z);
        for (int idx : poses[i].projectorIndex)
            objectInProjector[i].push_back(object[i][static_cast<size_t>(idx)]);
    }

    const LmProblem problem = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r,
                                  Eigen::MatrixXd* J) {
        r.resize(rows);
        if (J)
            J->setZero(rows, L.size());
        const cv::Matx33d Kp(x[0], 0, x[2], 0, x[1], x[3], 0, 0, 1);
        std::vector<double> Dp(x.data() + 4, x.data() + 4 + L.distCount);
        const cv::Vec3d rE(x[L.extrinsic()], x[L.extrinsic() + 1], x[L.extrinsic() + 2]);
        const cv::Vec3d tE(x[L.extrinsic() + 3], x[L.extrinsic() + 4], x[L.extrinsic() + 5]);
        int row = 0;
        for (int i = 0; i < L.poses; ++i) {
            const ProcamPose& p = poses[static_cast<size_t>(i)];
            const int at = L.pose(i);
            const cv::Vec3d rB(x[at], x[at + 1], x[at + 2]), tB(x[at + 3], x[at + 4], x[at + 5]);
            // The camera's view of the board.
            std::vector<cv::Point2d> img;
            cv::Mat jac;
            cv::projectPoints(object[static_cast<size_t>(i)], rB, tB, Kc, Dc, img, jac);
            const int n = static_cast<int>(p.object.size());
            for (int k = 0; k < n; ++k) {
                r[row + 2 * k] = img[static_cast<size_t>(k)].x - p.camera[static_cast<size_t>(k)].x;
                r[row + 2 * k + 1] =
                    img[static_cast<size_t>(k)].y - p.camera[static_cast<size_t>(k)].y;
            }
            if (J) {
                addBlock(*J, row, at, jac, 0, n);     // d/d rotation of the board pose
                addBlock(*J, row, at + 3, jac, 3, n); // d/d translation
            }
            row += 2 * n;
            // The projector's: board -> camera -> projector.
            const int m = static_cast<int>(p.projector.size());
            if (m == 0)
                continue;
            cv::Mat r3, t3, dr3dr1, dr3dt1, dr3dr2, dr3dt2, dt3dr1, dt3dt1, dt3dr2, dt3dt2;
            cv::composeRT(cv::Mat(rB), cv::Mat(tB), cv::Mat(rE), cv::Mat(tE), r3, t3, dr3dr1,
                          dr3dt1, dr3dr2, dr3dt2, dt3dr1, dt3dt1, dt3dr2, dt3dt2);
            cv::Mat jp;
            cv::projectPoints(objectInProjector[static_cast<size_t>(i)], r3, t3, Kp, Dp, img, jp);
            for (int k = 0; k < m; ++k) {
                r[row + 2 * k] =
                    img[static_cast<size_t>(k)].x - p.projector[static_cast<size_t>(k)].x;
                r[row + 2 * k + 1] =
                    img[static_cast<size_t>(k)].y - p.projector[static_cast<size_t>(k)].y;
            }
            if (J) {
                // Columns of jp: rotation (0..2), translation (3..5), f (6, 7), c (8, 9),
                // distortion (10 ...).
                for (int k = 0; k < 2 * m; ++k) {
                    const double* jr = jp.ptr<double>(k);
                    (*J)(row + k, 0) = jr[6];
                    (*J)(row + k, 1) = jr[7];
                    (*J)(row + k, 2) = jr[8];
                    (*J)(row + k, 3) = jr[9];
                    for (int d = 0; d < L.distCount; ++d)
                        (*J)(row + k, 4 + d) = jr[10 + d];
                }
                addBlock(*J, row, at, jp, 0, m, &dr3dr1); // board rotation
                addBlock(*J, row, at, jp, 3, m, &dt3dr1);
                addBlock(*J, row, at + 3, jp, 0, m, &dr3dt1); // board translation
                addBlock(*J, row, at + 3, jp, 3, m, &dt3dt1);
                addBlock(*J, row, L.extrinsic(), jp, 0, m, &dr3dr2); // camera -> projector
                addBlock(*J, row, L.extrinsic(), jp, 3, m, &dt3dr2);
                addBlock(*J, row, L.extrinsic() + 3, jp, 0, m, &dr3dt2);
                addBlock(*J, row, L.extrinsic() + 3, jp, 3, m, &dt3dt2);
            }
            row += 2 * m;
        }
    };

    Eigen::VectorXd x = pack(L, fit, poses);
    fit.lm = levenbergMarquardt(x, problem, options);
    unpack(L, x, fit, poses);

    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    problem(x, r, &J);
    const double dof = std::max(1, rows - L.size());
    const double variance = r.squaredNorm() / dof;
    const Eigen::MatrixXd A = J.transpose() * J;
    const auto ldlt = A.ldlt();
    for (int k = 0; k < 4; ++k) {
        Eigen::VectorXd e = Eigen::VectorXd::Zero(L.size());
        e[k] = 1.0;
        const double c = ldlt.solve(e)[k];
        fit.projectorStd[k] = c > 0 && std::isfinite(c) ? std::sqrt(variance * c) : INFINITY;
    }
}

std::vector<double> projectorErrors(const ProcamFit& fit, const ProcamPose& pose) {
    std::vector<double> out;
    if (pose.projector.empty())
        return out;
    std::vector<cv::Point3d> inProjector;
    for (int idx : pose.projectorIndex) {
        const cv::Point3f& o = pose.object[static_cast<size_t>(idx)];
        inProjector.emplace_back(
            fit.cameraToProjector.apply(pose.boardToCamera.apply(cv::Vec3d(o.x, o.y, o.z))));
    }
    for (size_t k = 0; k < inProjector.size(); ++k) {
        const cv::Point3d& X = inProjector[k];
        const cv::Point2d q = fit.projector.project(cv::Vec3d(X.x, X.y, X.z));
        out.push_back(std::hypot(q.x - pose.projector[k].x, q.y - pose.projector[k].y));
    }
    return out;
}

std::vector<double> cameraErrors(const geometry::CameraModel& camera, const ProcamPose& pose) {
    std::vector<double> out;
    for (size_t k = 0; k < pose.object.size(); ++k) {
        const cv::Point3f& o = pose.object[k];
        const cv::Point2d q = camera.project(pose.boardToCamera.apply(cv::Vec3d(o.x, o.y, o.z)));
        out.push_back(std::hypot(q.x - pose.camera[k].x, q.y - pose.camera[k].y));
    }
    return out;
}

} // namespace vl::calibration
