// levenberg_marquardt.cpp
#include "pipeline/calibration/levenberg_marquardt.h"

#include <cmath>

#include <Eigen/Cholesky>

namespace vl::calibration {

LmResult levenbergMarquardt(Eigen::VectorXd& x, const LmProblem& problem,
                            const LmOptions& options) {
    LmResult result;
    Eigen::VectorXd r, rTry;
    Eigen::MatrixXd J;
    problem(x, r, &J);
    double cost = r.squaredNorm();
    result.initialCost = cost;
    double lambda = options.initialLambda;
    for (result.iterations = 0; result.iterations < options.maxIterations; ++result.iterations) {
        const Eigen::MatrixXd A = J.transpose() * J;
        const Eigen::VectorXd g = J.transpose() * r;
        Eigen::VectorXd diag = A.diagonal();
        for (Eigen::Index i = 0; i < diag.size(); ++i)
            if (!(diag[i] > 0))
                diag[i] = 1e-12; // a parameter no residual depends on stays where it is
        bool improved = false;
        // Raise the damping until a step lowers the cost (or the damping says no step will).
        while (lambda < 1e16) {
            Eigen::MatrixXd damped = A;
            damped.diagonal() += lambda * diag;
            const Eigen::VectorXd dx = damped.ldlt().solve(-g);
            if (!dx.allFinite()) {
                lambda *= 10;
                continue;
            }
            const Eigen::VectorXd xTry = x + dx;
            problem(xTry, rTry, nullptr);
            const double costTry = rTry.allFinite() ? rTry.squaredNorm() : INFINITY;
            if (costTry < cost) {
                const double drop = cost - costTry;
                const double step = dx.norm();
                x = xTry;
                cost = costTry;
                lambda = std::max(lambda / 10, 1e-12);
                improved = true;
                if (drop <= options.relativeCostTolerance * cost ||
                    step <= options.relativeStepTolerance * (x.norm() + 1e-12)) {
                    result.converged = true;
                }
                break;
            }
            lambda *= 10;
        }
        if (!improved) {
            result.converged = true; // no descent step left: a minimum
            break;
        }
        problem(x, r, &J);
        if (result.converged)
            break;
    }
    result.finalCost = cost;
    return result;
}

} // namespace vl::calibration
