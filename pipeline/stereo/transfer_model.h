// transfer_model.h - the weak left -> right constraint of the IAS paper (its homography), in
// rectified pixels: where a left vein point and its direction are expected in the right view.
//
// Two forms:
//  - a general homography H (what a feature-based estimate gives);
//  - a disparity surface d(x, y) = c0 + c1 x + c2 y [+ c3 x^2 + c4 x y + c5 y^2]: the right
//    point is (x - d, y). In rectified coordinates the homographies induced by planes are
//    exactly the affine disparity surfaces (degree 1), so "the plane-induced homography" and
//    "the homography refined from matched points, constrained to be consistent with the
//    epipolar geometry" are both this form; degree 2 follows the dome of a hand.
// Polynomial terms use coordinates divided by kScale to keep the normal equations balanced.
#pragma once

#include <array>
#include <span>

#include <opencv2/core.hpp>

namespace vl::stereo {

class TransferModel {
public:
    static constexpr double kScale = 1000.0;

    TransferModel() = default;
    static TransferModel homography(const cv::Matx33d& H);
    static TransferModel disparity(std::span<const double> coefficients); // 1, 3 or 6 of them
    // The plane n . X = c (rectified frame, unit n) seen by a pair with this focal length and
    // baseline.
    static TransferModel plane(const cv::Vec3d& normal, double c, double focal, double baseline);

    // The same transfer with `delta` more disparity everywhere (a homography: followed by a
    // shift of -delta along x).
    [[nodiscard]] TransferModel shifted(double delta) const;

    [[nodiscard]] bool valid() const { return valid_; }
    [[nodiscard]] bool isHomography() const { return isHomography_; }
    [[nodiscard]] int degree() const { return degree_; }
    [[nodiscard]] const std::array<double, 6>& coefficients() const { return c_; }
    [[nodiscard]] const cv::Matx33d& matrix() const { return H_; }

    // Expected disparity at a left rectified point (for a homography: x - H(p).x).
    [[nodiscard]] double disparityAt(cv::Point2d left) const;
    [[nodiscard]] cv::Point2d map(cv::Point2d left) const;
    // The image of a unit direction at `left` (unit, through the model's Jacobian).
    [[nodiscard]] cv::Point2d mapDirection(cv::Point2d left, cv::Point2d direction) const;

private:
    cv::Matx33d H_ = cv::Matx33d::eye();
    std::array<double, 6> c_{};
    int degree_ = 0;
    bool isHomography_ = false;
    bool valid_ = false;
};

// Least-squares fit of a disparity surface of `degree` (1 or 2; 0 = constant) to points with
// their disparities and weights; Tukey reweighting over `iterations` rounds rejects outliers.
// Returns an invalid model when the points do not determine it. `residualSigma` receives the
// robust spread (1.4826 x the median absolute residual) of the final fit.
TransferModel fitDisparitySurface(std::span<const cv::Point2d> points,
                                  std::span<const double> disparities, int degree, int iterations,
                                  std::span<double> weights, double* residualSigma);

} // namespace vl::stereo
