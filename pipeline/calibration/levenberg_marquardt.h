// levenberg_marquardt.h - a small dense Levenberg-Marquardt solver for the joint
// camera-projector fit (tens to a few hundred parameters, thousands of residuals).
//
// Steps solve (J^T J + lambda diag(J^T J)) dx = -J^T r: Marquardt's scaling makes the damping
// independent of the parameters' units (focal lengths in thousands of pixels next to
// distortion coefficients of 0.01). Written here rather than taken from cv::LMSolver because
// that one's damping and stopping rules are not documented, and the fit's accuracy is asserted.
#pragma once

#include <functional>

#include <Eigen/Core>

namespace vl::calibration {

struct LmOptions {
    int maxIterations = 200;
    double initialLambda = 1e-3;
    // Stop when a step lowers the cost by less than this share of it, or moves the parameters
    // by less than this share of their norm.
    double relativeCostTolerance = 1e-12;
    double relativeStepTolerance = 1e-12;
};

struct LmResult {
    int iterations = 0;
    double initialCost = 0.0; // sum of squared residuals
    double finalCost = 0.0;
    bool converged = false; // a tolerance was met (not only the iteration limit)
};

// Residuals r(x) and, when J is not null, their Jacobian dr/dx (rows = residuals).
using LmProblem =
    std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd* J)>;

// Minimises |r(x)|^2 from the start x (overwritten with the solution).
LmResult levenbergMarquardt(Eigen::VectorXd& x, const LmProblem& problem,
                            const LmOptions& options = {});

} // namespace vl::calibration
