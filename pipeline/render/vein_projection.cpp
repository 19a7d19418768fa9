// vein_projection.cpp - see vein_projection.h.
#include "pipeline/render/vein_projection.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "pipeline/render/depth_colours.h"

namespace vl::render {

Expected<VeinProjector> VeinProjector::create(const geometry::Rig& rig,
                                              const VeinProjectionParams& params) {
    if (!rig.hasProjector())
        return Error::badInput("no projector calibration (proj_K, proj_dist, proj_size, proj_R, "
                               "proj_T): the veins cannot be drawn for the projector");
    if (!rig.projector->isValid())
        return Error::badInput("projector calibration is not valid");
    return VeinProjector(*rig.projector, *rig.leftToProjector, params);
}

VeinProjector::VeinProjector(const geometry::CameraModel& projector,
                             const geometry::RigidTransform& pose,
                             const VeinProjectionParams& params)
    : projector_(projector)
    , leftToProjector_(pose)
    , params_(params) {
    coverage_.create(projector_.size);
    coverage_.setTo(0);
}

bool VeinProjector::project(const cv::Vec3f& point, cv::Point2d& pixel, double& depth) const {
    const cv::Vec3d p = leftToProjector_.apply(cv::Vec3d(point));
    if (!(p[2] > 1.0))
        return false;
    pixel = projector_.project(p);
    depth = p[2];
    return true;
}

void VeinProjector::drawPiece(cv::Point2d a, cv::Point2d b, double ra, double rb, cv::Vec3b ca,
                              cv::Vec3b cb, cv::Mat& frame) {
    const double reach = std::max(ra, rb) + 1.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x, b.x) - reach)));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y, b.y) - reach)));
    const int x1 =
        std::min(frame.cols - 1, static_cast<int>(std::ceil(std::max(a.x, b.x) + reach)));
    const int y1 =
        std::min(frame.rows - 1, static_cast<int>(std::ceil(std::max(a.y, b.y) + reach)));
    if (x0 > x1 || y0 > y1)
        return;
    dirty_ |= cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
    const cv::Point2d ab = b - a;
    const double len2 = ab.dot(ab);
    for (int y = y0; y <= y1; ++y) {
        float* cov = coverage_.ptr<float>(y);
        cv::Vec3b* px = frame.ptr<cv::Vec3b>(y);
        for (int x = x0; x <= x1; ++x) {
            const cv::Point2d ap(x - a.x, y - a.y);
            const double u = len2 > 1e-12 ? std::clamp(ap.dot(ab) / len2, 0.0, 1.0) : 0.0;
            const double dx = ap.x - u * ab.x, dy = ap.y - u * ab.y;
            const double r = ra + u * (rb - ra);
            // Area coverage of a straight edge: linear over the pixel straddling it.
            const double c = std::clamp(r + 0.5 - std::sqrt(dx * dx + dy * dy), 0.0, 1.0);
            if (c <= cov[x])
                continue;
            cov[x] = static_cast<float>(c);
            for (int k = 0; k < 3; ++k)
                px[x][k] = static_cast<uint8_t>(std::lround(ca[k] + u * (cb[k] - ca[k])));
        }
    }
}

void VeinProjector::drawSet(const stereo::VeinSet& veins, double widthScale, cv::Mat& frame,
                            ProjectionStats& stats) {
    const double f = 0.5 * (projector_.fx() + projector_.fy());
    const auto colourOf = [&](const stereo::VeinSample& s) {
        return params_.depthColours ? depthColour(s.depthMm) : params_.colour;
    };
    for (const stereo::VeinCurve& v : veins.veins) {
        const auto samples = veins.samplesOf(v);
        if (samples.size() < 2)
            continue;
        const cv::Rect before = dirty_;
        cv::Point2d pa;
        double za = 0;
        size_t ia = 0;
        bool haveA = project(samples[0].position, pa, za);
        double run = 0;
        for (size_t k = 1; k < samples.size(); ++k) {
            run += cv::norm(samples[k].position - samples[k - 1].position);
            if (run < params_.pieceMm && k + 1 < samples.size())
                continue;
            cv::Point2d pb;
            double zb = 0;
            const bool haveB = project(samples[k].position, pb, zb);
            if (haveA && haveB) {
                const double ra =
                    std::max(0.5 * params_.minWidthPx, widthScale * samples[ia].radiusMm * f / za);
                const double rb =
                    std::max(0.5 * params_.minWidthPx, widthScale * samples[k].radiusMm * f / zb);
                drawPiece(pa, pb, ra, rb, colourOf(samples[ia]), colourOf(samples[k]), frame);
            }
            pa = pb;
            za = zb;
            ia = k;
            haveA = haveB;
            run = 0;
        }
        if (dirty_ != before)
            ++stats.veins;
    }
}

ProjectionStats VeinProjector::draw(const stereo::VeinSet& veins, cv::Mat& frame,
                                    const stereo::VeinSet* unmeasured) {
    const auto t0 = std::chrono::steady_clock::now();
    ProjectionStats stats;
    frame.create(projector_.size, CV_8UC3);
    frame.setTo(cv::Scalar::all(0));
    if (!dirty_.empty())
        coverage_(dirty_).setTo(0);
    dirty_ = {};
    drawSet(veins, params_.widthScale, frame, stats);
    if (unmeasured)
        drawSet(*unmeasured, params_.widthScale * params_.unmeasuredWidthScale, frame, stats);
    // Colours were written at full strength where a piece covered a pixel best; scale them by
    // that coverage.
    if (!dirty_.empty())
        for (int y = dirty_.y; y < dirty_.y + dirty_.height; ++y) {
            const float* cov = coverage_.ptr<float>(y);
            cv::Vec3b* px = frame.ptr<cv::Vec3b>(y);
            for (int x = dirty_.x; x < dirty_.x + dirty_.width; ++x) {
                if (cov[x] <= 0.f)
                    continue;
                ++stats.pixels;
                if (cov[x] < 1.f)
                    for (int k = 0; k < 3; ++k)
                        px[x][k] = static_cast<uint8_t>(std::lround(px[x][k] * cov[x]));
            }
        }
    stats.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return stats;
}

} // namespace vl::render
