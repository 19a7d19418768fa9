// stereo_geometry.cpp - see stereo_geometry.h.
#include "pipeline/stereo/stereo_geometry.h"

#include <cmath>

namespace vl::stereo {

cv::Point2d undistortPixel(const geometry::CameraModel& camera, cv::Point2d pixel) {
    const cv::Matx33d& K = camera.K;
    // Distorted normalised coordinates (inverse of the upper-triangular K).
    const double yd = (pixel.y - K(1, 2)) / K(1, 1);
    const double xd = (pixel.x - K(0, 2) - K(0, 1) * yd) / K(0, 0);
    if (camera.dist.empty())
        return {xd, yd};
    // Newton on distort(x) = xd with a forward-difference Jacobian: distortion is smooth and
    // close to the identity, so 3-5 steps reach machine precision from x = xd.
    cv::Point2d x(xd, yd);
    constexpr double h = 1e-7;
    for (int it = 0; it < 12; ++it) {
        const cv::Point2d f = camera.distortNormalized(x);
        const double rx = f.x - xd, ry = f.y - yd;
        if (rx * rx + ry * ry < 1e-26)
            break;
        const cv::Point2d fx = camera.distortNormalized({x.x + h, x.y});
        const cv::Point2d fy = camera.distortNormalized({x.x, x.y + h});
        const double a = (fx.x - f.x) / h, b = (fy.x - f.x) / h;
        const double c = (fx.y - f.y) / h, d = (fy.y - f.y) / h;
        const double det = a * d - b * c;
        if (std::abs(det) < 1e-12)
            break;
        x.x -= (d * rx - b * ry) / det;
        x.y -= (-c * rx + a * ry) / det;
    }
    return x;
}

StereoGeometry::StereoGeometry(const geometry::Rig& rig)
    : rig_(rig) {
    const cv::Matx33d& R = rig.leftToRight.R;
    const cv::Vec3d centre = rig.leftToRight.centre(); // right camera centre, left frame
    baseline_ = cv::norm(centre);
    const cv::Vec3d e1 = centre / baseline_;
    // The mean optical axis keeps both cameras' rotations into the common frame small.
    const cv::Vec3d axisL(0, 0, 1);
    const cv::Vec3d axisR = R.t() * cv::Vec3d(0, 0, 1);
    const cv::Vec3d axis = cv::normalize(axisL + axisR);
    const cv::Vec3d e2 = cv::normalize(axis.cross(e1));
    const cv::Vec3d e3 = e1.cross(e2);
    leftToRect_ = cv::Matx33d(e1[0], e1[1], e1[2], e2[0], e2[1], e2[2], e3[0], e3[1], e3[2]);
    rightToRect_ = leftToRect_ * R.t();
    rectToLeft_ = leftToRect_.t();
    rectToRight_ = rightToRect_.t();
    focal_ = 0.25 * (rig.left.fx() + rig.left.fy() + rig.right.fx() + rig.right.fy());

    // Closest approach of the two optical axes: c_l + s a_l = c_r + u a_r (least squares).
    const cv::Vec3d w = -centre; // c_l - c_r
    const double a = axisL.dot(axisL), b = axisL.dot(axisR), c = axisR.dot(axisR);
    const double d = axisL.dot(w), e = axisR.dot(w);
    const double den = a * c - b * b;
    if (den > 1e-9) {
        const double s = (b * e - c * d) / den, u = (a * e - b * d) / den;
        convergence_ = 0.5 * (s * axisL + (centre + u * axisR));
    }
}

cv::Point2d StereoGeometry::normalize(Side s, cv::Point2d pixel) const {
    return undistortPixel(camera(s), pixel);
}

cv::Point2d StereoGeometry::rectify(Side s, cv::Point2d pixel, cv::Point2d* normalized) const {
    const cv::Point2d n = normalize(s, pixel);
    if (normalized)
        *normalized = n;
    const cv::Vec3d v = toRectified(s) * cv::Vec3d(n.x, n.y, 1.0);
    return {focal_ * v[0] / v[2], focal_ * v[1] / v[2]};
}

cv::Point2d StereoGeometry::unrectify(Side s, cv::Point2d r) const {
    const cv::Vec3d v =
        (s == Side::Left ? rectToLeft_ : rectToRight_) * cv::Vec3d(r.x / focal_, r.y / focal_, 1.0);
    return {v[0] / v[2], v[1] / v[2]};
}

cv::Point2d StereoGeometry::rectifiedToPixel(Side s, cv::Point2d r) const {
    const cv::Point2d n = unrectify(s, r);
    return camera(s).project(cv::Vec3d(n.x, n.y, 1.0));
}

bool StereoGeometry::projectRectified(Side s, const cv::Vec3d& p, cv::Point2d& r) const {
    cv::Vec3d v = leftToRect_ * p;
    if (s == Side::Right)
        v[0] -= baseline_;
    if (!(v[2] > 1e-9))
        return false;
    r = {focal_ * v[0] / v[2], focal_ * v[1] / v[2]};
    return true;
}

cv::Vec3d StereoGeometry::pointFromDisparity(cv::Point2d r, double d) const {
    const double z = focal_ * baseline_ / d;
    return rectToLeft_ * cv::Vec3d(r.x * z / focal_, r.y * z / focal_, z);
}

} // namespace vl::stereo
