// synthetic_scan.cpp
#include "tests/structured_light/synthetic_scan.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace vl::test {

using structured_light::GrayAxis;
using structured_light::GrayCodeLayout;

namespace {

// Pinhole inverse with a fixed-point undistortion (test images are small; no OpenCV per call).
cv::Vec3d pixelRay(const geometry::CameraModel& cam, cv::Point2d px) {
    const double yn = (px.y - cam.K(1, 2)) / cam.K(1, 1);
    const double xn = (px.x - cam.K(0, 2) - cam.K(0, 1) * yn) / cam.K(0, 0);
    cv::Point2d u(xn, yn);
    if (!cam.dist.empty()) {
        for (int i = 0; i < 30; ++i) {
            const cv::Point2d d = cam.distortNormalized(u);
            u += cv::Point2d(xn, yn) - d;
        }
    }
    return cv::normalize(cv::Vec3d(u.x, u.y, 1.0));
}

cv::Matx33d lookAt(const cv::Vec3d& from, const cv::Vec3d& target) {
    const cv::Vec3d z = cv::normalize(target - from);
    const cv::Vec3d x = cv::normalize(cv::Vec3d(0, 1, 0).cross(z));
    const cv::Vec3d y = z.cross(x);
    return {x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]};
}

} // namespace

std::vector<cv::Mat> renderSequence(const GrayCodeLayout& layout, cv::Size cameraSize,
                                    const SampleMapping& mapping, const SyntheticOptions& o) {
    return renderSequence(layout.columns(), layout.rows(), cameraSize, mapping, o);
}

namespace {

// Distribution of a coordinate over a camera pixel's footprint: the mapping, affine over the
// pixel, sends the unit square to c + a X + b Y with X, Y uniform on [-1/2, 1/2]; this is the
// share of the footprint whose coordinate is below t (a trapezoid's cumulative distribution).
double footprintCdf(double t, double c, double a, double b) {
    a = std::abs(a);
    b = std::abs(b);
    if (a < b)
        std::swap(a, b);
    const double x = t - c;
    const double h = (a + b) / 2;
    if (x <= -h)
        return 0.0;
    if (x >= h)
        return 1.0;
    if (b < 1e-12)
        return 0.5 + x / a;
    const double m = (a - b) / 2;
    if (std::abs(x) <= m)
        return 0.5 + x / a;
    if (x > 0)
        return 1.0 - (h - x) * (h - x) / (2 * a * b);
    return (h + x) * (h + x) / (2 * a * b);
}

// Share of the footprint that sees white projector pixels along one axis.
template <class IsWhite>
double whiteShare(double c, double a, double b, int dimension, IsWhite isWhite) {
    const double half = (std::abs(a) + std::abs(b)) / 2;
    const int j0 = std::max(0, static_cast<int>(std::floor(c - half + 0.5)));
    const int j1 = std::min(dimension - 1, static_cast<int>(std::floor(c + half + 0.5)));
    double share = 0.0;
    double from = -1e30;
    bool white = isWhite(j0);
    for (int j = j0 + 1; j <= j1 + 1; ++j) {
        const bool w = j <= j1 ? isWhite(j) : !white;
        if (w == white)
            continue;
        const double edge = j - 0.5;
        if (white)
            share +=
                footprintCdf(edge, c, a, b) - (from < -1e29 ? 0.0 : footprintCdf(from, c, a, b));
        from = edge;
        white = w;
    }
    return std::clamp(share, 0.0, 1.0);
}

} // namespace

std::vector<cv::Mat> renderSequence(const GrayAxis& columns, const GrayAxis& rows,
                                    cv::Size cameraSize, const SampleMapping& mapping,
                                    const SyntheticOptions& o) {
    const int s = std::max(1, o.supersample);
    const int w = cameraSize.width, h = cameraSize.height;
    // Pixels wholly on the surface: the mapping's local affine form, for exact area coverage.
    // Pixels on an edge of the lit region: point samples (s x s).
    struct Footprint {
        float u = 0, ux = 0, uy = 0, v = 0, vx = 0, vy = 0, reflectance = 0;
        int samples = -1; // -1 = whole pixel (affine); else index of the first point sample
    };
    struct Sample {
        int col = -1, row = -1;
        float reflectance = 0.0f;
    };
    std::vector<Footprint> pixels(static_cast<size_t>(w) * h);
    std::vector<Sample> samples;
    cv::Mat hitMask(cameraSize, CV_32F, cv::Scalar(0));
    const auto inside = [&](const std::optional<SampleHit>& hit) {
        return hit && hit->projector.x >= -0.5 && hit->projector.y >= -0.5 &&
               hit->projector.x < columns.dimension - 0.5 &&
               hit->projector.y < rows.dimension - 0.5;
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Footprint& fp = pixels[static_cast<size_t>(y) * w + x];
            const auto c = mapping({double(x), double(y)});
            const auto l = mapping({x - 0.5, double(y)}), r = mapping({x + 0.5, double(y)});
            const auto t = mapping({double(x), y - 0.5}), b = mapping({double(x), y + 0.5});
            bool whole = inside(c) && inside(l) && inside(r) && inside(t) && inside(b);
            if (whole) {
                for (const double dx : {-0.5, 0.5})
                    for (const double dy : {-0.5, 0.5})
                        whole = whole && inside(mapping({x + dx, y + dy}));
            }
            if (whole) {
                fp.u = static_cast<float>(c->projector.x);
                fp.v = static_cast<float>(c->projector.y);
                fp.ux = static_cast<float>(r->projector.x - l->projector.x);
                fp.uy = static_cast<float>(b->projector.x - t->projector.x);
                fp.vx = static_cast<float>(r->projector.y - l->projector.y);
                fp.vy = static_cast<float>(b->projector.y - t->projector.y);
                fp.reflectance = static_cast<float>(c->reflectance);
                hitMask.at<float>(y, x) = 1.0f;
                continue;
            }
            fp.samples = static_cast<int>(samples.size());
            for (int sy = 0; sy < s; ++sy)
                for (int sx = 0; sx < s; ++sx) {
                    const cv::Point2d p(x - 0.5 + (sx + 0.5) / s, y - 0.5 + (sy + 0.5) / s);
                    Sample smp;
                    const auto hit = mapping(p);
                    if (inside(hit)) {
                        smp = {static_cast<int>(std::floor(hit->projector.x + 0.5)),
                               static_cast<int>(std::floor(hit->projector.y + 0.5)),
                               static_cast<float>(hit->reflectance)};
                        hitMask.at<float>(y, x) += 1.0f / static_cast<float>(s * s);
                    }
                    samples.push_back(smp);
                }
        }

    cv::RNG rng(o.seed);
    const int count = 2 + 2 * (columns.bits + rows.bits);
    std::vector<cv::Mat> out;
    out.reserve(static_cast<size_t>(count));
    cv::Mat direct(cameraSize, CV_32F), noise(cameraSize, CV_32F);
    for (int index = 0; index < count; ++index) {
        // Which pattern: 0 white, 1 black, then col pos/neg pairs, then row pairs.
        int axis = -1, bit = 0;
        bool positive = true;
        if (index >= 2) {
            const int i = index - 2;
            axis = i < 2 * columns.bits ? 0 : 1;
            const int j = axis == 0 ? i : i - 2 * columns.bits;
            bit = j / 2;
            positive = j % 2 == 0;
        }
        const auto colWhite = [&](int j) { return columns.isWhite(j, bit) == positive; };
        const auto rowWhite = [&](int j) { return rows.isWhite(j, bit) == positive; };
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Footprint& fp = pixels[static_cast<size_t>(y) * w + x];
                double light = 0.0;
                if (fp.samples < 0) {
                    double share = index == 0 ? 1.0 : 0.0;
                    if (axis == 0)
                        share = whiteShare(fp.u, fp.ux, fp.uy, columns.dimension, colWhite);
                    else if (axis == 1)
                        share = whiteShare(fp.v, fp.vx, fp.vy, rows.dimension, rowWhite);
                    light = fp.reflectance * (share + (1.0 - share) * o.blackLevel);
                } else {
                    double sum = 0.0;
                    for (int k = 0; k < s * s; ++k) {
                        const Sample& smp = samples[static_cast<size_t>(fp.samples + k)];
                        if (smp.col < 0)
                            continue;
                        bool white = index == 0;
                        if (axis == 0)
                            white = colWhite(smp.col);
                        else if (axis == 1)
                            white = rowWhite(smp.row);
                        sum += smp.reflectance * (white ? 1.0 : o.blackLevel);
                    }
                    light = sum / (s * s);
                }
                direct.at<float>(y, x) = static_cast<float>(o.whiteLevel * light);
            }
        if (o.blurSigmaPx > 0)
            cv::GaussianBlur(direct, direct, cv::Size(), o.blurSigmaPx);
        cv::Mat img = direct.clone();
        if (o.globalFraction > 0) {
            cv::Mat g;
            if (o.globalRadiusPx > 0) {
                cv::GaussianBlur(direct, g, cv::Size(), o.globalRadiusPx);
            } else {
                const double meanLit = cv::sum(direct)[0] / std::max(1.0, cv::sum(hitMask)[0]);
                g = cv::Mat(cameraSize, CV_32F, cv::Scalar(meanLit));
            }
            img += o.globalFraction * g.mul(hitMask);
        }
        img += o.ambient;
        if (o.noiseSigma > 0) {
            rng.fill(noise, cv::RNG::NORMAL, 0.0, o.noiseSigma);
            img += noise;
        }
        cv::Mat img8;
        img.convertTo(img8, CV_8U); // rounds and saturates
        out.push_back(img8);
    }
    return out;
}

Surface planeSurface(const cv::Vec3d& point, const cv::Vec3d& normal) {
    const cv::Vec3d n = cv::normalize(normal);
    return {[point, n](const cv::Vec3d& o, const cv::Vec3d& d) -> std::optional<SurfaceHit> {
        const double den = n.dot(d);
        if (std::abs(den) < 1e-9)
            return std::nullopt;
        const double t = n.dot(point - o) / den;
        if (t <= 0)
            return std::nullopt;
        return SurfaceHit{t, n};
    }};
}

Surface sphereSurface(const cv::Vec3d& centre, double radius) {
    return {[centre, radius](const cv::Vec3d& o, const cv::Vec3d& d) -> std::optional<SurfaceHit> {
        const cv::Vec3d oc = o - centre;
        const double b = oc.dot(d);
        const double c = oc.dot(oc) - radius * radius;
        const double disc = b * b - c;
        if (disc < 0)
            return std::nullopt;
        const double t = -b - std::sqrt(disc);
        if (t <= 0)
            return std::nullopt;
        return SurfaceHit{t, cv::normalize(o + t * d - centre)};
    }};
}

SampleMapping rigMapping(const geometry::Rig& rig, bool rightView, const Surface& surface) {
    const geometry::CameraModel cam = rightView ? rig.right : rig.left;
    const geometry::RigidTransform toLeft =
        rightView ? rig.leftToRight.inverse() : geometry::RigidTransform{};
    const geometry::CameraModel proj = *rig.projector;
    const geometry::RigidTransform leftToProj = *rig.leftToProjector;
    const cv::Vec3d projCentre = leftToProj.centre();
    return [=](cv::Point2d px) -> std::optional<SampleHit> {
        const cv::Vec3d origin = toLeft.t;
        const cv::Vec3d dir = toLeft.R * pixelRay(cam, px);
        const auto hit = surface.intersect(origin, dir);
        if (!hit)
            return std::nullopt;
        const cv::Vec3d X = origin + hit->distance * dir;
        cv::Vec3d n = hit->normal;
        if (n.dot(origin - X) < 0)
            n = -n; // the side facing the camera
        const cv::Vec3d toProj = cv::normalize(projCentre - X);
        const double cosine = n.dot(toProj);
        if (cosine <= 0.05)
            return std::nullopt; // the projector does not light this side
        // Self-occlusion towards the projector (spheres): the first hit along the projector ray.
        const auto back = surface.intersect(projCentre, -toProj);
        if (back && cv::norm(projCentre - back->distance * toProj - X) > 1e-3)
            return std::nullopt;
        const cv::Vec3d Xp = leftToProj.apply(X);
        if (Xp[2] <= 0)
            return std::nullopt;
        return SampleHit{proj.project(Xp), cosine};
    };
}

geometry::Rig syntheticRig(cv::Size cameraSize, double workingDistanceMm) {
    geometry::Rig rig;
    const double scale = cameraSize.width / 1280.0;
    geometry::CameraModel cam;
    cam.K = cv::Matx33d(2200 * scale, 0, cameraSize.width / 2.0 - 0.5 + 3.0 * scale, 0,
                        2200 * scale, cameraSize.height / 2.0 - 0.5 - 2.0 * scale, 0, 0, 1);
    cam.size = cameraSize;
    rig.left = cam;
    rig.right = cam;
    const cv::Vec3d target(0, 0, workingDistanceMm);
    const cv::Vec3d rightCentre(110, 0, 0);
    const cv::Matx33d Rr = lookAt(rightCentre, target);
    rig.leftToRight = {Rr, -(Rr * rightCentre)};
    geometry::CameraModel proj;
    const cv::Size projSize(static_cast<int>(std::lround(1280 * scale)),
                            static_cast<int>(std::lround(720 * scale)));
    proj.K = cv::Matx33d(2000 * scale, 0, projSize.width / 2.0 - 0.5, 0, 2000 * scale,
                         projSize.height / 2.0 - 0.5 + 40 * scale, 0, 0, 1);
    proj.dist = {0.02, -0.01, 0.0, 0.0};
    proj.size = projSize;
    rig.projector = proj;
    const cv::Vec3d projCentre(52, 38, -5); // between the cameras, below the baseline
    const cv::Matx33d Rp = lookAt(projCentre, target);
    rig.leftToProjector = geometry::RigidTransform{Rp, -(Rp * projCentre)};
    return rig;
}

} // namespace vl::test
