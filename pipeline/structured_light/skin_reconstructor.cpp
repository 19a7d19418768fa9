// skin_reconstructor.cpp - the per-pixel loops are written out in float with one division per
// triangulation: they run for every decoded pixel of a scan.
#include "pipeline/structured_light/skin_reconstructor.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <thread>

namespace vl::structured_light {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr uint8_t kBothPrecise = DecodedView::kUPrecise | DecodedView::kVPrecise;

// Sets a row of a float image to NaN (cv::Mat::setTo allocates a scratch buffer per call).
void clearRow(cv::Mat& m, int y) {
    float* row = m.ptr<float>(y);
    std::fill(row, row + m.cols, kNaN);
}

// The point lambda * (rx, ry, 1) of frame A seen from frame B (X_B = R X_A + t) at normalised
// coordinates (p, q): least squares over the two image equations X_x - p X_z = 0 and
// X_y - q X_z = 0, each linear in lambda, weighted wp and wq. err2 is the squared residual and
// gainP2/gainQ2 the squared sensitivities to lambda, all scaled by zB^2 (no division needed).
struct Fit {
    float lambda = 0, zB = 0, err2 = 0, gainP2 = 0, gainQ2 = 0;
};

inline bool triangulate(const float* R, const float* t, float rx, float ry, float p, float q,
                        float wp, float wq, Fit& f) {
    const float ax = R[0] * rx + R[1] * ry + R[2];
    const float ay = R[3] * rx + R[4] * ry + R[5];
    const float az = R[6] * rx + R[7] * ry + R[8];
    const float a1 = ax - p * az, b1 = t[0] - p * t[2];
    const float a2 = ay - q * az, b2 = t[1] - q * t[2];
    const float den = wp * a1 * a1 + wq * a2 * a2;
    if (!(den > 0.0f))
        return false;
    f.lambda = -(wp * a1 * b1 + wq * a2 * b2) / den;
    f.zB = f.lambda * az + t[2];
    if (!(f.zB > 0.0f))
        return false;
    const float r1 = a1 * f.lambda + b1, r2 = a2 * f.lambda + b2;
    f.err2 = r1 * r1 + r2 * r2;
    f.gainP2 = a1 * a1;
    f.gainQ2 = a2 * a2;
    return true;
}

} // namespace

SkinReconstructor::Pair SkinReconstructor::makePair(const geometry::RigidTransform& T,
                                                    const geometry::CameraModel& to) {
    Pair p;
    for (int i = 0; i < 9; ++i)
        p.R[i] = static_cast<float>(T.R.val[i]);
    for (int i = 0; i < 3; ++i)
        p.t[i] = static_cast<float>(T.t[i]);
    p.focal = static_cast<float>(std::sqrt(to.fx() * to.fy()));
    return p;
}

SkinReconstructor::SkinReconstructor(const geometry::Rig& rig, const GrayAxis& columns,
                                     const GrayAxis& rows, const ReconstructionParams& params)
    : rig_(rig)
    , columns_(columns)
    , rows_(rows)
    , params_(params)
    , leftRays_(rig.left)
    , rightRays_(rig.right)
    , rightRaysInterp_(rig.right, 2)
    , rightToLeft_(rig.leftToRight.inverse()) {
    if (rig_.hasProjector()) {
        projectorRays_ = RayTable(*rig_.projector, 2);
        leftToProjector_ = makePair(*rig_.leftToProjector, *rig_.projector);
        rightToProjector_ = makePair(rig_.leftToProjector->after(rightToLeft_), *rig_.projector);
    }
    leftToRight_ = makePair(rig_.leftToRight, rig_.right);
    const auto cellCount = static_cast<size_t>(columns_.codes) * static_cast<size_t>(rows_.codes);
    moments_.resize(cellCount);
    maps_.assign(cellCount, CellMap{kNaN, 0, 0, 0, 0, 0, 0, 0});
    for (int h = 0; h < 2; ++h) {
        touched_[h].reserve(cellCount);
        leftSeen_[h].resize(cellCount);
        checks_[h].resize(cellCount);
    }
}

void SkinReconstructor::fitRightCells(const DecodedView& right, int half) {
    // Each half reads every pixel but sums only its own cells (in the same order as one pass).
    std::vector<int>& touched = touched_[half];
    const int lo = half == 0 ? 0 : scan_.splitCell;
    const int hi = half == 0 ? scan_.splitCell : std::numeric_limits<int>::max();
    if (lo >= hi)
        return;
    for (int y = 0; y < right.u.rows; ++y) {
        const float* u = right.u.ptr<float>(y);
        const float* v = right.v.ptr<float>(y);
        const int32_t* cell = right.cell.ptr<int32_t>(y);
        const uint8_t* flags = right.flags.ptr<uint8_t>(y);
        const auto fy = static_cast<float>(y);
        for (int x = 0; x < right.u.cols; ++x) {
            if (cell[x] < lo || cell[x] >= hi || (flags[x] & kBothPrecise) != kBothPrecise)
                continue;
            CellMoments& c = moments_[static_cast<size_t>(cell[x])];
            if (c.n == 0) {
                c.xref = static_cast<float>(x);
                c.yref = fy;
                c.uref = u[x];
                c.vref = v[x];
                touched.push_back(cell[x]); // within the capacity reserved for every cell
            }
            const float du = u[x] - c.uref, dv = v[x] - c.vref;
            const float px = static_cast<float>(x) - c.xref, py = fy - c.yref;
            c.n += 1;
            c.su += du;
            c.sv += dv;
            c.suu += du * du;
            c.suv += du * dv;
            c.svv += dv * dv;
            c.sx += px;
            c.sy += py;
            c.sux += du * px;
            c.svx += dv * px;
            c.suy += du * py;
            c.svy += dv * py;
        }
    }
    const auto minPixels = static_cast<float>(std::max(3, params_.minCellPixels));
    int cells = 0;
    // The cells are far apart in a table larger than the caches: fetched a few cells ahead.
    constexpr size_t kAhead = 8;
    for (size_t k = 0; k < touched.size(); ++k) {
        if (k + kAhead < touched.size()) {
            const auto ahead = static_cast<size_t>(touched[k + kAhead]);
            __builtin_prefetch(&moments_[ahead], 1);
            __builtin_prefetch(&maps_[ahead], 1);
        }
        const int i = touched[k];
        CellMoments& c = moments_[static_cast<size_t>(i)];
        const CellMoments s = c;
        c = CellMoments{}; // cleared for the next scan
        if (s.n < minPixels)
            continue;
        // Normal equations M [x0 xu xv]^T = [sx sux svx]^T, M = [n su sv; su suu suv;
        // sv suv svv], by Cramer's rule (well conditioned when the cell's pixels span both
        // directions).
        const double n = s.n, su = s.su, sv = s.sv, suu = s.suu, suv = s.suv, svv = s.svv;
        const double c00 = suu * svv - suv * suv, c01 = su * svv - suv * sv,
                     c02 = su * suv - suu * sv;
        const double det = n * c00 - su * c01 + sv * c02;
        if (!(std::abs(det) > 1e-6 * n * n * n))
            continue;
        CellMap& m = maps_[static_cast<size_t>(i)];
        const auto solve = [&](double b0, double b1, double b2, float& k0, float& k1, float& k2) {
            k0 = static_cast<float>(
                (b0 * c00 - su * (b1 * svv - suv * b2) + sv * (b1 * suv - suu * b2)) / det);
            k1 = static_cast<float>(
                (n * (b1 * svv - suv * b2) - b0 * c01 + sv * (su * b2 - b1 * sv)) / det);
            k2 = static_cast<float>(
                (n * (suu * b2 - b1 * suv) - su * (su * b2 - b1 * sv) + b0 * c02) / det);
        };
        solve(s.sx, s.sux, s.svx, m.x0, m.xu, m.xv);
        solve(s.sy, s.suy, s.svy, m.y0, m.yu, m.yv);
        m.x0 += s.xref;
        m.y0 += s.yref;
        m.uref = s.uref;
        m.vref = s.vref;
        ++cells;
    }
    stats_[half].stereoCells += cells;
}

void SkinReconstructor::prepare(SkinCloud& out) {
    out.leftDepth.create(rig_.left.size, CV_32FC1);
    for (int y = 0; y < out.leftDepth.rows; ++y)
        clearRow(out.leftDepth, y);
    leftRemoved_.create(rig_.left.size, CV_8UC1);
    leftRemoved_.setTo(0);
    size_t capacity = static_cast<size_t>(rig_.left.size.area());
    if (params_.useProjector && rig_.hasProjector() && params_.addRightOnly) {
        if (rightDepth_.size() != rig_.right.size) { // (as reconstruct() keeps it: cleared)
            rightDepth_.create(rig_.right.size, CV_32FC1);
            for (int y = 0; y < rightDepth_.rows; ++y)
                clearRow(rightDepth_, y);
            rightRows_.assign(static_cast<size_t>(rig_.right.size.height), 0);
        }
        rightRemoved_.create(rig_.right.size, CV_8UC1);
        rightRemoved_.setTo(0);
        capacity += static_cast<size_t>(rig_.right.size.area());
    }
    out.points.resize(std::max(out.points.size(), capacity)); // written once, capacity kept
    out.points.clear();
    for (std::vector<int>& touched : touched_) {
        if (!touched.empty())
            continue; // cells of the last scan (reconstruct() resets their maps)
        touched.resize(touched.capacity());
        touched.clear();
    }
}

Status SkinReconstructor::reconstruct(const DecodedView* left, const DecodedView* right,
                                      SkinCloud& out, int threads) {
    if (left && left->size() != rig_.left.size)
        return Error::badInput("reconstruction: left view is not the left camera's size");
    if (right && right->size() != rig_.right.size)
        return Error::badInput("reconstruction: right view is not the right camera's size");
    const bool projector = params_.useProjector && rig_.hasProjector();
    const bool stereo = params_.useStereo && left && right;
    if (!projector && !stereo)
        return Error::badInput("reconstruction: needs the projector calibration or both views");

    // Everything that may allocate happens here, before the phases.
    scan_ = Scan{};
    scan_.left = left;
    scan_.right = right;
    scan_.out = &out;
    scan_.projector = projector;
    scan_.stereo = stereo;
    scan_.rightOnly = right && projector && (params_.addRightOnly || !left);
    scan_.leftMid = rig_.left.size.height / 2;
    scan_.rightMid = rig_.right.size.height / 2;
    out.stats = {};
    out.leftDepth.create(rig_.left.size, CV_32FC1);
    leftRemoved_.create(rig_.left.size, CV_8UC1);
    size_t capacity = left ? static_cast<size_t>(rig_.left.size.area()) : 0;
    if (scan_.rightOnly) {
        if (rightDepth_.size() != rig_.right.size) {
            rightDepth_.create(rig_.right.size, CV_32FC1);
            for (int y = 0; y < rightDepth_.rows; ++y)
                clearRow(rightDepth_, y);
            rightRows_.assign(static_cast<size_t>(rig_.right.size.height), 0);
        }
        rightRemoved_.create(rig_.right.size, CV_8UC1);
        capacity += static_cast<size_t>(rig_.right.size.area());
    }
    // The phases resize the points within this capacity (and overwrite every one of them: a
    // scan like the last one does not even zero-fill them).
    out.points.reserve(capacity);
    stats_[0] = stats_[1] = {};
    kept_[0][0] = kept_[0][1] = kept_[1][0] = kept_[1][1] = 0;
    if (stereo) {
        for (std::vector<int>& touched : touched_) {
            for (const int i : touched)
                maps_[static_cast<size_t>(i)].x0 = kNaN;
            touched.clear();
        }
        // The fit's halves split the cells at the middle row of the right view (any split
        // gives the same maps; this one about halves the work); on one thread half 0 takes
        // them all (one pass over the view).
        scan_.splitCell =
            threads >= 2 ? static_cast<int>(maps_.size() / 2) : std::numeric_limits<int>::max();
        for (int y = scan_.rightMid; threads >= 2 && y < right->cell.rows; ++y) {
            const int32_t* cell = right->cell.ptr<int32_t>(y);
            const int32_t* found =
                std::find_if(cell, cell + right->cell.cols, [](int32_t c) { return c >= 0; });
            if (found != cell + right->cell.cols) {
                scan_.splitCell = *found;
                break;
            }
        }
    }

    if (threads >= 2) {
        // The second half on a thread of its own, phase by phase: the caller releases a phase,
        // runs its half, waits for the other's, and does the step between phases.
        std::atomic<int> released{-1}, done{0};
        const auto waitFor = [](std::atomic<int>& a, int atLeast) {
            for (int v = a.load(std::memory_order_acquire); v < atLeast;
                 v = a.load(std::memory_order_acquire))
                a.wait(v, std::memory_order_acquire);
        };
        std::optional<std::jthread> helper;
        try {
            helper.emplace([&] {
                for (int p = 0; p < kPhases; ++p) {
                    waitFor(released, p);
                    runPhase(p, 1);
                    done.store(p + 1, std::memory_order_release);
                    done.notify_one();
                }
            });
        } catch (const std::system_error&) {
            helper.reset(); // no thread to be had: one thread does both halves
        }
        if (helper) {
            for (int p = 0; p < kPhases; ++p) {
                released.store(p, std::memory_order_release);
                released.notify_one();
                runPhase(p, 0);
                waitFor(done, p + 1);
                endPhase(p);
            }
            return {};
        }
    }
    for (int p = 0; p < kPhases; ++p) {
        runPhase(p, 0);
        runPhase(p, 1);
        endPhase(p);
    }
    return {};
}

void SkinReconstructor::runPhase(int phase, int half) {
    const Scan& s = scan_;
    switch (phase) {
    case kFit:
        if (s.stereo)
            fitRightCells(*s.right, half);
        break;
    case kLeft: {
        std::fill(leftSeen_[half].begin(), leftSeen_[half].end(), uint8_t{0});
        const auto [y0, y1] = band(half, s.out->leftDepth.rows, s.leftMid);
        for (int y = y0; y < y1; ++y)
            clearRow(s.out->leftDepth, y);
        if (s.left) {
            std::fill(checks_[half].begin(), checks_[half].end(), CellCheck{});
            triangulateLeft(*s.left, half);
        }
        break;
    }
    case kMarkLeft:
        if (s.left) {
            const auto [y0, y1] = band(half, s.out->leftDepth.rows, s.leftMid);
            kept_[0][half] = markIsolated(s.out->leftDepth, rig_.left.fx(), leftRemoved_, y0, y1,
                                          nullptr, stats_[half].rejectedIsolated);
        }
        if (s.rightOnly)
            rightOnlyDepth(*s.right, half);
        break;
    case kEmitLeft:
        if (s.left)
            emitLeft(half);
        if (s.rightOnly) {
            const auto [y0, y1] = band(half, rightDepth_.rows, s.rightMid);
            kept_[1][half] = markIsolated(rightDepth_, rig_.right.fx(), rightRemoved_, y0, y1,
                                          &rightRows_, stats_[half].rejectedIsolated);
        }
        break;
    case kEmitRight:
        if (s.rightOnly)
            emitRight(half);
        break;
    default:
        break;
    }
}

void SkinReconstructor::endPhase(int phase) {
    SkinCloud& out = *scan_.out;
    if (phase == kMarkLeft) {
        out.points.resize(static_cast<size_t>(kept_[0][0] + kept_[0][1])); // within capacity
    } else if (phase == kEmitLeft) {
        out.points.resize(out.points.size() + static_cast<size_t>(kept_[1][0] + kept_[1][1]));
    } else if (phase == kEmitRight) {
        ReconstructionStats& st = out.stats;
        for (const ReconstructionStats& h : stats_) {
            st.leftDecoded += h.leftDecoded;
            st.fused += h.fused;
            st.checked += h.checked;
            st.projectorOnly += h.projectorOnly;
            st.stereoOnly += h.stereoOnly;
            st.rejectedCoarse += h.rejectedCoarse;
            st.rejectedEpipolar += h.rejectedEpipolar;
            st.rejectedDisagreement += h.rejectedDisagreement;
            st.rejectedIsolated += h.rejectedIsolated;
            st.rightOnlyPoints += h.rightOnlyPoints;
            st.stereoCells += h.stereoCells;
        }
        st.leftPoints = scan_.left ? kept_[0][0] + kept_[0][1] : 0;
    }
}

void SkinReconstructor::triangulateLeft(const DecodedView& left, int half) {
    const bool projector = scan_.projector, stereo = scan_.stereo;
    SkinCloud& out = *scan_.out;
    ReconstructionStats st = stats_[half];
    uint8_t* seen = leftSeen_[half].data();
    CellCheck* checks = checks_[half].data();
    const auto minZ = static_cast<float>(params_.minDepthMm);
    const auto maxZ = static_cast<float>(params_.maxDepthMm);
    const auto maxDiff = static_cast<float>(params_.maxDisagreementMm);
    const bool requirePrecise = params_.requirePrecise;
    // Epipolar tolerances in normalised units (compared as squares, scaled by zB^2).
    const float pf = leftToProjector_.focal, rf = leftToRight_.focal;
    const auto epiP = static_cast<float>(params_.maxEpipolarErrorPx) / pf;
    const auto epiR = static_cast<float>(params_.maxEpipolarErrorPx) / rf;
    const float halfU = 0.5f * static_cast<float>(columns_.pixelsPerCode) / pf;
    const float halfV = 0.5f * static_cast<float>(rows_.pixelsPerCode) / pf;
    // Information (1 / variance of the depth) per unit squared gain / zB^2.
    const float infoP =
        pf * pf / static_cast<float>(params_.projectorNoisePx * params_.projectorNoisePx);
    const float infoR = rf * rf / static_cast<float>(params_.cameraNoisePx * params_.cameraNoisePx);
    // Without the projector the stereo depth is the result, so it is needed at every pixel.
    const bool perPixel = params_.stereoPerPixel || !projector;
    const auto reach = static_cast<float>(params_.checkReachPx);

    const auto [y0, y1] = band(half, left.u.rows, scan_.leftMid);
    for (int y = y0; y < y1; ++y) {
        const float* u = left.u.ptr<float>(y);
        const float* v = left.v.ptr<float>(y);
        const int32_t* cell = left.cell.ptr<int32_t>(y);
        const uint8_t* flags = left.flags.ptr<uint8_t>(y);
        const cv::Point2f* rays = leftRays_.row(y);
        float* depth = out.leftDepth.ptr<float>(y);
        for (int x = 0; x < left.u.cols; ++x) {
            if (cell[x] < 0)
                continue;
            ++st.leftDecoded;
            const auto ci = static_cast<size_t>(cell[x]);
            seen[ci] = 1;
            const float rx = rays[x].x, ry = rays[x].y;
            const bool uPrecise = flags[x] & DecodedView::kUPrecise;
            const bool vPrecise = flags[x] & DecodedView::kVPrecise;

            // The weights (one division each) are only needed where the two depths are fused.
            float zP = 0, gainP = 0, zB2P = 0, zS = 0, gainS = 0, zB2S = 0;
            bool haveP = false, haveS = false;
            cv::Point2f n;
            Fit f;
            if (projector && projectorRays_.interpolate(u[x], v[x], n)) {
                // A stripe-centre coordinate carries little: weighted down so that the precise
                // one decides, and allowed half a stripe of error.
                if (triangulate(leftToProjector_.R, leftToProjector_.t, rx, ry, n.x, n.y,
                                uPrecise ? 1.0f : 0.01f, vPrecise ? 1.0f : 0.01f, f)) {
                    const bool uMajor = f.gainP2 >= f.gainQ2;
                    if (requirePrecise && !(uMajor ? uPrecise : vPrecise)) {
                        ++st.rejectedCoarse;
                    } else {
                        const float allowed =
                            epiP +
                            ((uMajor ? vPrecise : uPrecise) ? 0.0f : (uMajor ? halfV : halfU));
                        if (f.err2 > allowed * allowed * f.zB * f.zB) {
                            ++st.rejectedEpipolar;
                            continue; // a wrong code: no depth from any path
                        }
                        zP = f.lambda;
                        gainP = uMajor ? f.gainP2 : f.gainQ2;
                        zB2P = f.zB * f.zB;
                        haveP = true;
                    }
                }
            }
            // The stereo depth: at every pixel, or where no check of this cell nearby exists.
            const CellMap& m = maps_[ci];
            CellCheck& check = checks[ci];
            const auto fx = static_cast<float>(x), fy = static_cast<float>(y);
            const bool nearCheck = check.verdict != 0 &&
                                   std::abs(fx - static_cast<float>(check.x)) <= reach &&
                                   std::abs(fy - static_cast<float>(check.y)) <= reach;
            if (stereo && m.x0 == m.x0 && (!requirePrecise || (uPrecise && vPrecise)) &&
                (perPixel || !haveP || !nearCheck)) {
                const float du = u[x] - m.uref, dv = v[x] - m.vref;
                if (rightRaysInterp_.interpolate(m.x0 + m.xu * du + m.xv * dv,
                                                 m.y0 + m.yu * du + m.yv * dv, n) &&
                    triangulate(leftToRight_.R, leftToRight_.t, rx, ry, n.x, n.y, 1.0f, 1.0f, f)) {
                    if (f.err2 > epiR * epiR * f.zB * f.zB) {
                        ++st.rejectedEpipolar;
                        continue;
                    }
                    zS = f.lambda;
                    gainS = std::max(f.gainP2, f.gainQ2);
                    zB2S = f.zB * f.zB;
                    haveS = true;
                }
            }
            float z;
            if (haveP && haveS) {
                const bool agree = std::abs(zP - zS) <= maxDiff;
                if (!perPixel && check.verdict == 0)
                    check = {static_cast<uint16_t>(x), static_cast<uint16_t>(y),
                             static_cast<uint8_t>(agree ? 1 : 2)};
                if (!agree) {
                    ++st.rejectedDisagreement;
                    continue;
                }
                if (perPixel) {
                    const float wP = infoP * gainP / zB2P, wS = infoR * gainS / zB2S;
                    z = (wP * zP + wS * zS) / (wP + wS);
                    ++st.fused;
                } else {
                    z = zP;
                    ++st.checked;
                }
            } else if (haveP) {
                if (nearCheck && check.verdict == 2) {
                    ++st.rejectedDisagreement;
                    continue;
                }
                z = zP;
                ++(nearCheck ? st.checked : st.projectorOnly);
            } else if (haveS) {
                z = zS;
                ++st.stereoOnly;
            } else {
                continue;
            }
            if (z >= minZ && z <= maxZ)
                depth[x] = z;
        }
    }
    stats_[half] = st;
}

void SkinReconstructor::rightOnlyDepth(const DecodedView& right, int half) {
    // Few right pixels are right-only: only the rows the last scan used are cleared, filtered
    // and read out.
    const auto [y0, y1] = band(half, right.u.rows, scan_.rightMid);
    for (int y = y0; y < y1; ++y)
        if (rightRows_[static_cast<size_t>(y)]) {
            clearRow(rightDepth_, y);
            rightRows_[static_cast<size_t>(y)] = 0;
        }
    ReconstructionStats& st = stats_[half];
    const auto minZ = static_cast<float>(params_.minDepthMm);
    const auto maxZ = static_cast<float>(params_.maxDepthMm);
    const float epi = static_cast<float>(params_.maxEpipolarErrorPx) / rightToProjector_.focal;
    const cv::Matx33f R = rightToLeft_.R;
    const cv::Vec3f t = rightToLeft_.t;
    const uint8_t* seen0 = leftSeen_[0].data();
    const uint8_t* seen1 = leftSeen_[1].data();
    for (int y = y0; y < y1; ++y) {
        const float* u = right.u.ptr<float>(y);
        const float* v = right.v.ptr<float>(y);
        const int32_t* cell = right.cell.ptr<int32_t>(y);
        const uint8_t* flags = right.flags.ptr<uint8_t>(y);
        const cv::Point2f* rays = rightRays_.row(y);
        float* depth = rightDepth_.ptr<float>(y);
        for (int x = 0; x < right.u.cols; ++x) {
            if (cell[x] < 0 || (seen0[cell[x]] | seen1[cell[x]]) != 0 ||
                (params_.requirePrecise && (flags[x] & kBothPrecise) != kBothPrecise))
                continue;
            cv::Point2f n;
            Fit f;
            if (!projectorRays_.interpolate(u[x], v[x], n) ||
                !triangulate(rightToProjector_.R, rightToProjector_.t, rays[x].x, rays[x].y, n.x,
                             n.y, 1.0f, 1.0f, f))
                continue;
            if (f.err2 > epi * epi * f.zB * f.zB) {
                ++st.rejectedEpipolar;
                continue;
            }
            // The depth range applies to the left camera's z.
            const cv::Vec3f X =
                R * cv::Vec3f(rays[x].x * f.lambda, rays[x].y * f.lambda, f.lambda) + t;
            if (X[2] >= minZ && X[2] <= maxZ) {
                depth[x] = f.lambda;
                rightRows_[static_cast<size_t>(y)] = 1;
            }
        }
    }
}

void SkinReconstructor::emitLeft(int half) {
    SkinCloud& out = *scan_.out;
    const auto [y0, y1] = band(half, out.leftDepth.rows, scan_.leftMid);
    cv::Point3f* p = out.points.data() + (half == 0 ? 0 : kept_[0][0]);
    for (int y = y0; y < y1; ++y) {
        float* depth = out.leftDepth.ptr<float>(y);
        const uint8_t* removed = leftRemoved_.ptr<uint8_t>(y);
        const cv::Point2f* rays = leftRays_.row(y);
        for (int x = 0; x < out.leftDepth.cols; ++x) {
            if (!(depth[x] == depth[x]))
                continue;
            if (removed[x]) {
                depth[x] = kNaN;
                continue;
            }
            *p++ = cv::Point3f(rays[x].x * depth[x], rays[x].y * depth[x], depth[x]);
        }
    }
}

void SkinReconstructor::emitRight(int half) {
    SkinCloud& out = *scan_.out;
    const auto [y0, y1] = band(half, rightDepth_.rows, scan_.rightMid);
    cv::Point3f* p =
        out.points.data() + (kept_[0][0] + kept_[0][1]) + (half == 0 ? 0 : kept_[1][0]);
    const cv::Matx33f R = rightToLeft_.R;
    const cv::Vec3f t = rightToLeft_.t;
    int points = 0;
    for (int y = y0; y < y1; ++y) {
        if (!rightRows_[static_cast<size_t>(y)])
            continue;
        float* depth = rightDepth_.ptr<float>(y);
        const uint8_t* removed = rightRemoved_.ptr<uint8_t>(y);
        const cv::Point2f* rays = rightRays_.row(y);
        for (int x = 0; x < rightDepth_.cols; ++x) {
            if (!(depth[x] == depth[x]))
                continue;
            if (removed[x]) {
                depth[x] = kNaN;
                continue;
            }
            const cv::Vec3f X =
                R * cv::Vec3f(rays[x].x * depth[x], rays[x].y * depth[x], depth[x]) + t;
            *p++ = cv::Point3f(X[0], X[1], X[2]);
            ++points;
        }
    }
    stats_[half].rightOnlyPoints += points;
}

int SkinReconstructor::markIsolated(const cv::Mat& depth, double focalPx, cv::Mat& removed, int y0,
                                    int y1, const std::vector<uint8_t>* rows,
                                    int& removedCount) const {
    // A point none of whose neighbours lies near it is a decoding error that survived the
    // checks (or a lone pixel on a silhouette): drop it. Decided on the unfiltered map (marked
    // in `removed`, applied when the points are read out), so the order does not matter and
    // two bands may be marked at once.
    const bool filter = params_.minAgreeingNeighbours > 0;
    const auto tol = static_cast<float>(params_.neighbourToleranceMm);
    // Between neighbouring pixels at depth z a surface of slope s steps by up to z tan(s) / f.
    const auto slope = static_cast<float>(
        std::tan(std::clamp(params_.maxSlopeDeg, 0.0, 89.0) * 3.14159265358979 / 180) / focalPx);
    const int need = params_.minAgreeingNeighbours;
    const int w = depth.cols, h = depth.rows;
    int kept = 0, dropped = 0;
    for (int y = y0; y < y1; ++y) {
        if (rows && (*rows)[static_cast<size_t>(y)] == 0)
            continue;
        const float* row = depth.ptr<float>(y);
        const float* up = y > 0 ? depth.ptr<float>(y - 1) : nullptr;
        const float* down = y + 1 < h ? depth.ptr<float>(y + 1) : nullptr;
        uint8_t* mark = removed.ptr<uint8_t>(y);
        for (int x = 0; x < w; ++x) {
            const float z = row[x];
            if (!(z == z))
                continue;
            if (!filter) {
                mark[x] = 0;
                ++kept;
                continue;
            }
            const float limit = tol + slope * z;
            const auto near = [&](const float* r, int xx) {
                return xx >= 0 && xx < w && std::abs(r[xx] - z) <= limit ? 1 : 0;
            };
            // NaN neighbours compare false and count as not agreeing.
            int agree = near(row, x - 1) + near(row, x + 1);
            if (agree < need && up)
                agree += near(up, x - 1) + near(up, x) + near(up, x + 1);
            if (agree < need && down)
                agree += near(down, x - 1) + near(down, x) + near(down, x + 1);
            const bool drop = agree < need;
            mark[x] = drop ? 1 : 0;
            dropped += drop ? 1 : 0;
            kept += drop ? 0 : 1;
        }
    }
    removedCount += dropped;
    return kept;
}

} // namespace vl::structured_light
