// vein_tree.h - the subcutaneous veins of a simulated hand and how they darken the skin.
//
// A tree of 3-8 smoothly curving veins (trunks from the wrist, branches towards the gaps between
// the knuckles), 1.5-4 mm across, centrelines 1-5 mm below the skin, sampled every 0.5 mm in the
// hand frame. Their appearance is traced along each viewing ray: below the skin point a camera
// (or the projector) sees, the ray continues straight into the tissue, and a vein darkens that
// pixel by a contrast that falls with its depth, spread by a scattering blur that widens with
// depth, as a function of the ray's closest approach to the centreline. So a vein appears where
// the ray passes over it: its image centreline is the projection of its 3D centreline, in every
// view, which is what lets stereo recover it.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "hal/sim/hand_shape.h"
#include "hal/sim/height_field.h"
#include "hal/sim/sim_random.h"

namespace vl::sim {

// How veins look in NIR. Peak darkening of a vein of radius r at depth d:
//   C = maxContrast * (1 - exp(-2r / sizeMm)) * exp(-(d - 1) / attenuationMm)
// and its cross profile is a box of width 2r convolved with a Gaussian of
//   sigma = blurBaseMm + blurPerMm * d.
struct VeinOptics {
    double maxContrast = 0.35;
    double attenuationMm = 1.6;
    double sizeMm = 1.5;
    double blurBaseMm = 0.3;
    double blurPerMm = 0.5;
    // Ground-truth masks hold a vein only where its peak contrast C is at least this.
    double visibilityFloor = 0.02;
};

struct VeinSample {
    cv::Vec3d point;       // centreline point, hand frame, mm
    double radius = 1;     // mm
    double depth = 2;      // distance to the nearest skin point, mm
    double contrast = 0.1; // peak darkening C
    double sigma = 1;      // scattering blur, mm
};

struct Vein {
    int id = 0;
    int parent = -1;      // the vein this one branches from, -1 for a trunk
    int parentIndex = -1; // the parent's sample it starts at
    std::vector<VeinSample> samples;
};

// What one ray sees of the veins.
struct VeinTrace {
    double transmission = 1; // product of (1 - darkening) over the veins near the ray
    bool inTube = false;     // the ray passes through a vein (closest approach <= radius)
    bool visible = false;    // ... of one whose contrast there is at least the visibility floor
};

class VeinTree {
public:
    VeinTree() = default;
    VeinTree(std::vector<Vein> veins, const VeinOptics& optics);

    static VeinTree generate(const HandShape& hand, const HeightField& skin,
                             const VeinOptics& optics, SimRandom& rng);

    [[nodiscard]] const std::vector<Vein>& veins() const { return veins_; }
    [[nodiscard]] const VeinOptics& optics() const { return optics_; }

    // Traces the straight subsurface ray from skin point `entry` along unit `dir` (hand frame,
    // pointing into the tissue) for `length` mm. `cache` holds one int per vein (start with all
    // -1): the closest segment found for the previous ray, which makes neighbouring rays cheap.
    VeinTrace trace(const cv::Vec3d& entry, const cv::Vec3d& dir, double length, int* cache) const;

    // Longest subsurface path that can still meet a vein.
    static constexpr double kTraceLengthMm = 12.0;

private:
    struct Range {
        int vein;
        int first, last; // segment indices
    };
    static std::vector<Vein> growVeins(const HandShape& hand, const HeightField& skin,
                                       const VeinOptics& optics, SimRandom& rng);
    void buildGrid();
    [[nodiscard]] double segmentDistance(int vein, int k, const cv::Vec3d& p0, const cv::Vec3d& p1,
                                         double& s) const;

    std::vector<Vein> veins_;
    VeinOptics optics_;
    // Uniform grid over (u, v): each cell lists the vein segments whose blur can reach it.
    double cell_ = 2.0;
    cv::Point2d origin_;
    int cols_ = 0, rows_ = 0;
    std::vector<std::vector<Range>> cells_;
};

// Peak darkening of a vein (see VeinOptics).
double veinContrast(const VeinOptics& optics, double radius, double depth);

} // namespace vl::sim
