// triangulator.cpp - see triangulator.h.
#include "pipeline/stereo/triangulator.h"

#include <cmath>

#include <Eigen/Dense>

namespace vl::stereo {

cv::Point2d Triangulator::project(Side side, const cv::Vec3d& p) const {
    const geometry::Rig& rig = geometry_->rig();
    if (side == Side::Left)
        return rig.left.project(p);
    return rig.right.project(rig.leftToRight.apply(p));
}

cv::Vec3d Triangulator::linear(cv::Point2d a, cv::Point2d b) const {
    const geometry::RigidTransform& T = geometry_->rig().leftToRight;
    // Rows of P1 = [I | 0] and P2 = [R | T].
    Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero();
    P1(0, 0) = P1(1, 1) = P1(2, 2) = 1.0;
    Eigen::Matrix<double, 3, 4> P2;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            P2(r, c) = T.R(r, c);
        P2(r, 3) = T.t[r];
    }
    Eigen::Matrix4d A;
    A.row(0) = a.x * P1.row(2) - P1.row(0);
    A.row(1) = a.y * P1.row(2) - P1.row(1);
    A.row(2) = b.x * P2.row(2) - P2.row(0);
    A.row(3) = b.y * P2.row(2) - P2.row(1);
    // Each row normalised: the four equations then count alike.
    for (int r = 0; r < 4; ++r)
        A.row(r) /= std::max(1e-12, A.row(r).norm());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(A.transpose() * A);
    const Eigen::Vector4d X = eig.eigenvectors().col(0);
    if (std::abs(X[3]) < 1e-15)
        return {0, 0, -1};
    return {X[0] / X[3], X[1] / X[3], X[2] / X[3]};
}

Triangulation Triangulator::triangulate(cv::Point2d ln, cv::Point2d rn, cv::Point2d lp,
                                        cv::Point2d rp) const {
    Triangulation t;
    cv::Vec3d X = linear(ln, rn);
    const auto residual = [&](const cv::Vec3d& P, double r[4]) {
        const cv::Point2d a = project(Side::Left, P), b = project(Side::Right, P);
        r[0] = a.x - lp.x;
        r[1] = a.y - lp.y;
        r[2] = b.x - rp.x;
        r[3] = b.y - rp.y;
    };
    const geometry::RigidTransform& T = geometry_->rig().leftToRight;
    if (!(X[2] > 0) || !(T.apply(X)[2] > 0))
        return t;
    double r[4];
    residual(X, r);
    for (int it = 0; it < iterations_; ++it) {
        // Forward differences: the projections are smooth at the scale of a micrometre.
        const double h = 1e-4 * std::max(1.0, std::abs(X[2]) * 1e-2);
        double J[4][3];
        for (int c = 0; c < 3; ++c) {
            cv::Vec3d Y = X;
            Y[c] += h;
            double q[4];
            residual(Y, q);
            for (int k = 0; k < 4; ++k)
                J[k][c] = (q[k] - r[k]) / h;
        }
        Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
        Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
        for (int k = 0; k < 4; ++k)
            for (int a = 0; a < 3; ++a) {
                Jtr[a] += J[k][a] * r[k];
                for (int b = 0; b < 3; ++b)
                    JtJ(a, b) += J[k][a] * J[k][b];
            }
        const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
        if (!step.allFinite())
            break;
        const cv::Vec3d Y = X + cv::Vec3d(step[0], step[1], step[2]);
        double q[4];
        residual(Y, q);
        if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] >
            r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3])
            break; // no better: the DLT point was already the minimum
        X = Y;
        std::copy(q, q + 4, r);
        if (step.norm() < 1e-7)
            break;
    }
    t.point = X;
    t.leftErrorPx = std::hypot(r[0], r[1]);
    t.rightErrorPx = std::hypot(r[2], r[3]);
    t.valid = X[2] > 0 && T.apply(X)[2] > 0;
    return t;
}

} // namespace vl::stereo
