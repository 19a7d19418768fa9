// skin_marks.h - the thin dark marks on the skin that a naive vein filter takes for veins:
// hairs, knuckle and wrist creases, the fine lines of the skin's micro-relief, and freckles.
//
// Marks live in the hand frame's (u, v) plane, so they appear consistently in every view. Each
// pixel integrates a mark over its footprint on the skin: a line of width w seen by a pixel of
// footprint f at offset rho darkens it by darkness * overlap(rho, w, f) / f.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "hal/sim/hand_shape.h"
#include "hal/sim/sim_random.h"

namespace vl::sim {

struct MarkSegment {
    cv::Vec2d a, b;
    double width = 0.05;   // mm
    double darkness = 0.3; // fraction of light absorbed inside the mark
};

struct MarkSpot {
    cv::Vec2d centre;
    double radius = 1;
    double darkness = 0.2;
};

class SkinMarks {
public:
    SkinMarks() = default;
    static SkinMarks generate(const HandShape& hand, SimRandom& rng);

    // Transmission (1 = no mark) at (u, v) for a pixel whose footprint on the skin is
    // `footprintMm` across.
    [[nodiscard]] double transmission(double u, double v, double footprintMm) const;
    [[nodiscard]] size_t segmentCount() const { return segments_.size(); }

private:
    void buildGrid();
    std::vector<MarkSegment> segments_;
    std::vector<MarkSpot> spots_;
    double cell_ = 1.0;
    cv::Point2d origin_;
    int cols_ = 0, rows_ = 0;
    std::vector<std::vector<int>> cells_; // index into segments_ (>= 0) or ~index into spots_
};

} // namespace vl::sim
