// transfer_prior.cpp - see transfer_prior.h.
#include "pipeline/stereo/transfer_prior.h"

#include <vector>

namespace vl::stereo {

TransferModel planePrior(const StereoGeometry& g, const PriorParams& p) {
    const cv::Vec3d c = g.convergencePoint();
    double z = g.rectifiedDepth(c);
    if (!(z > 50.0) || z > 5000.0)
        z = p.workingDistanceMm;
    // In the rectified frame the plane is Z = z: a constant disparity.
    return TransferModel::plane({0, 0, 1}, z, g.focal(), g.baseline());
}

Expected<TransferModel> skinPrior(const StereoGeometry& g, const structured_light::SkinModel& skin,
                                  const PriorParams& p, int degree) {
    const cv::Size size = g.rig().left.size;
    const int n = std::max(4, p.skinSamples);
    std::vector<cv::Point2d> points;
    std::vector<double> disparities;
    points.reserve(static_cast<size_t>(n * n));
    disparities.reserve(static_cast<size_t>(n * n));
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const cv::Point2d px((i + 0.5) * size.width / n, (j + 0.5) * size.height / n);
            const auto s = skin.atPixel(px);
            if (!s)
                continue;
            const cv::Vec3d vein = s->point - p.veinDepthMm * s->normal;
            cv::Point2d r;
            if (!g.projectRectified(Side::Left, vein, r))
                continue;
            const double z = g.rectifiedDepth(vein);
            points.push_back(r);
            disparities.push_back(g.focal() * g.baseline() / z);
        }
    if (points.size() < 12)
        return Error::failed("skin model covers " + std::to_string(points.size()) + " of " +
                             std::to_string(n * n) +
                             " sample points of the left view: too few for a prior");
    std::vector<double> weights(points.size());
    TransferModel m = fitDisparitySurface(points, disparities, degree, 2, weights, nullptr);
    if (!m.valid())
        return Error::failed("skin samples do not determine a disparity surface");
    return m;
}

TransferModel buildPrior(const StereoGeometry& g, const PriorParams& p,
                         const structured_light::SkinModel* skin) {
    if (skin && !skin->empty() && p.source != PriorSource::Plane) {
        auto m = skinPrior(g, *skin, p, p.source == PriorSource::SkinSurface ? 2 : 1);
        if (m)
            return *m;
    }
    return planePrior(g, p);
}

} // namespace vl::stereo
