// skin_marks.cpp - drawing the marks and integrating them over a pixel's footprint.
#include "hal/sim/skin_marks.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hal/sim/gradient_noise.h"

namespace vl::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMaxFootprint = 0.6; // mm; marks are looked up this far beyond their edge

cv::Vec2d dir(double a) {
    return {std::cos(a), std::sin(a)};
}

// A gently curved polyline of `n` segments starting at p.
void addCurve(std::vector<MarkSegment>& out, cv::Vec2d p, double angle, double length,
              double bendPerSegment, int n, double width, double darkness) {
    const double step = length / n;
    for (int i = 0; i < n; ++i) {
        const cv::Vec2d q = p + step * dir(angle);
        out.push_back({p, q, width, darkness});
        p = q;
        angle += bendPerSegment;
    }
}

double overlap(double rho, double w, double f) {
    return std::max(0.0, std::min(rho + 0.5 * f, 0.5 * w) - std::max(rho - 0.5 * f, -0.5 * w));
}

} // namespace

SkinMarks SkinMarks::generate(const HandShape& hand, SimRandom& rng) {
    SkinMarks m;
    const cv::Rect2d box = hand.extent();
    auto onHand = [&](cv::Vec2d p) { return hand.baseHeight(p[0], p[1]) > 2.0; };
    auto randomPoint = [&]() {
        const double u = rng.uniform(box.x, box.x + box.width);
        const double v = rng.uniform(box.y, box.y + box.height);
        return cv::Vec2d(u, v);
    };

    // Hairs: a seed-dependent density and darkness (fair hair barely shows in NIR); they follow
    // a smooth flow field roughly along the hand.
    const double density = rng.uniform();
    const int hairs = static_cast<int>(density * density * 500);
    const double hairDark = rng.uniform(0.15, 0.7);
    const GradientNoise flow(rng.next());
    for (int i = 0, tries = 0; i < hairs && tries < hairs * 20; ++tries) {
        const cv::Vec2d p = randomPoint();
        if (!onHand(p) || p[0] > hand.knuckleU() + 25)
            continue;
        const double angle = 40 * kDeg * flow.at(p[0] / 30, p[1] / 30) + rng.normal(0, 10 * kDeg);
        const double length = rng.uniform(3, 12);
        const double bend = rng.normal(0, 8 * kDeg);
        const double width = rng.uniform(0.03, 0.08);
        const double dark = hairDark * rng.uniform(0.5, 1.0);
        addCurve(m.segments_, p, angle, length, bend, 3, width, dark);
        ++i;
    }
    // Knuckle creases: short arcs across each knuckle.
    for (const HandBump& k : hand.knuckles()) {
        const int n = rng.uniformInt(3, 6);
        for (int i = 0; i < n; ++i) {
            const double du = rng.normal(0, 3);
            const double dv = rng.normal(0, 2);
            const cv::Vec2d c = k.centre + cv::Vec2d(du, dv);
            const double length = rng.uniform(5, 12);
            const double angle = std::numbers::pi / 2 + rng.normal(0, 10 * kDeg);
            const double bend = rng.normal(0, 6 * kDeg);
            const double width = rng.uniform(0.12, 0.3);
            const double dark = rng.uniform(0.12, 0.3);
            addCurve(m.segments_, c - 0.5 * length * dir(angle), angle, length, bend, 4, width,
                     dark);
        }
    }
    // Wrist creases: long shallow curves across the wrist.
    const int wrist = rng.uniformInt(2, 3);
    double u = hand.wristU() - rng.uniform(5, 12);
    for (int i = 0; i < wrist; ++i) {
        const double halfSpan = hand.halfWidth() * 0.8;
        const double angle = std::numbers::pi / 2 + rng.normal(0, 4 * kDeg);
        const double bend = rng.normal(0, 2 * kDeg);
        const double width = rng.uniform(0.25, 0.5);
        const double dark = rng.uniform(0.12, 0.25);
        addCurve(m.segments_, cv::Vec2d(u, 0) - halfSpan * dir(angle), angle, 2 * halfSpan, bend, 8,
                 width, dark);
        u -= rng.uniform(4, 9);
    }
    // Micro-relief lines: two families of short lines at about +-40 degrees (the rhombic
    // pattern of the skin's surface).
    const int lines = rng.uniformInt(150, 450);
    for (int i = 0, tries = 0; i < lines && tries < lines * 20; ++tries) {
        const cv::Vec2d p = randomPoint();
        if (!onHand(p))
            continue;
        const double family = rng.sign();
        const double angle = family * rng.uniform(30, 50) * kDeg;
        const double length = rng.uniform(1.5, 5);
        const double width = rng.uniform(0.06, 0.14);
        const double dark = rng.uniform(0.04, 0.12);
        addCurve(m.segments_, p, angle, length, 0, 1, width, dark);
        ++i;
    }
    const int spots = rng.uniformInt(0, 8);
    for (int i = 0, tries = 0; i < spots && tries < 200; ++tries) {
        const cv::Vec2d p = randomPoint();
        if (!onHand(p))
            continue;
        const double radius = rng.uniform(0.3, 1.8);
        const double dark = rng.uniform(0.08, 0.35);
        m.spots_.push_back({p, radius, dark});
        ++i;
    }
    m.buildGrid();
    return m;
}

void SkinMarks::buildGrid() {
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (const MarkSegment& s : segments_)
        for (const cv::Vec2d& p : {s.a, s.b}) {
            u0 = std::min(u0, p[0]);
            u1 = std::max(u1, p[0]);
            v0 = std::min(v0, p[1]);
            v1 = std::max(v1, p[1]);
        }
    for (const MarkSpot& s : spots_) {
        u0 = std::min(u0, s.centre[0] - s.radius);
        u1 = std::max(u1, s.centre[0] + s.radius);
        v0 = std::min(v0, s.centre[1] - s.radius);
        v1 = std::max(v1, s.centre[1] + s.radius);
    }
    if (u0 > u1)
        return;
    const double margin = kMaxFootprint + 1.0;
    origin_ = {u0 - margin, v0 - margin};
    cols_ = static_cast<int>(std::ceil((u1 - u0 + 2 * margin) / cell_)) + 1;
    rows_ = static_cast<int>(std::ceil((v1 - v0 + 2 * margin) / cell_)) + 1;
    cells_.assign(static_cast<size_t>(cols_) * static_cast<size_t>(rows_), {});
    auto add = [&](double lo_u, double hi_u, double lo_v, double hi_v, int index) {
        const int c0 = std::max(0, static_cast<int>((lo_u - origin_.x) / cell_));
        const int c1 = std::min(cols_ - 1, static_cast<int>((hi_u - origin_.x) / cell_));
        const int r0 = std::max(0, static_cast<int>((lo_v - origin_.y) / cell_));
        const int r1 = std::min(rows_ - 1, static_cast<int>((hi_v - origin_.y) / cell_));
        for (int r = r0; r <= r1; ++r)
            for (int c = c0; c <= c1; ++c)
                cells_[static_cast<size_t>(r) * static_cast<size_t>(cols_) + static_cast<size_t>(c)]
                    .push_back(index);
    };
    for (size_t i = 0; i < segments_.size(); ++i) {
        const MarkSegment& s = segments_[i];
        const double m = 0.5 * s.width + kMaxFootprint;
        add(std::min(s.a[0], s.b[0]) - m, std::max(s.a[0], s.b[0]) + m,
            std::min(s.a[1], s.b[1]) - m, std::max(s.a[1], s.b[1]) + m, static_cast<int>(i));
    }
    for (size_t i = 0; i < spots_.size(); ++i) {
        const MarkSpot& s = spots_[i];
        const double m = s.radius + kMaxFootprint;
        add(s.centre[0] - m, s.centre[0] + m, s.centre[1] - m, s.centre[1] + m,
            ~static_cast<int>(i));
    }
}

double SkinMarks::transmission(double u, double v, double footprintMm) const {
    if (cells_.empty())
        return 1;
    const int c = static_cast<int>((u - origin_.x) / cell_);
    const int r = static_cast<int>((v - origin_.y) / cell_);
    if (c < 0 || r < 0 || c >= cols_ || r >= rows_)
        return 1;
    const double f = std::clamp(footprintMm, 0.02, kMaxFootprint);
    const cv::Vec2d p(u, v);
    double t = 1;
    for (int index :
         cells_[static_cast<size_t>(r) * static_cast<size_t>(cols_) + static_cast<size_t>(c)]) {
        if (index >= 0) {
            const MarkSegment& s = segments_[static_cast<size_t>(index)];
            const cv::Vec2d ab = s.b - s.a;
            const double len2 = ab.dot(ab);
            const double k = len2 > 0 ? std::clamp((p - s.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
            const double rho = cv::norm(p - (s.a + k * ab));
            if (rho < 0.5 * (s.width + f))
                t *= 1 - s.darkness * overlap(rho, s.width, f) / f;
        } else {
            const MarkSpot& s = spots_[static_cast<size_t>(~index)];
            const double rho = cv::norm(p - s.centre);
            const double edge = std::clamp((s.radius + 0.5 * f - rho) / f, 0.0, 1.0);
            t *= 1 - s.darkness * edge;
        }
    }
    return t;
}

} // namespace vl::sim
