// stereo_calibration.cpp
#include "pipeline/calibration/stereo_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <opencv2/calib3d.hpp>

#include "pipeline/calibration/epipolar_error.h"

namespace vl::calibration {

namespace {

std::string pairName(const StereoView& v) {
    if (v.left && v.right)
        return v.left->name + " + " + v.right->name;
    return v.left ? v.left->name : (v.right ? v.right->name : std::string("(empty view)"));
}

double rotationAngleDeg(const cv::Matx33d& a, const cv::Matx33d& b) {
    const cv::Matx33d d = a * b.t();
    const double c = std::clamp((cv::trace(d) - 1.0) / 2.0, -1.0, 1.0);
    return std::acos(c) * 180.0 / CV_PI;
}

std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

// Board -> camera rotation of one view, from the camera's intrinsics.
std::optional<cv::Matx33d> boardRotation(const std::vector<cv::Point3f>& object,
                                         const std::vector<cv::Point2f>& corners,
                                         const geometry::CameraModel& cam) {
    cv::Vec3d rvec, tvec;
    try {
        if (!cv::solvePnP(object, corners, cam.K, cam.dist, rvec, tvec, false,
                          cv::SOLVEPNP_ITERATIVE))
            return std::nullopt;
    } catch (const cv::Exception&) {
        return std::nullopt;
    }
    cv::Matx33d R;
    cv::Rodrigues(rvec, R);
    return R;
}

struct PairSet {
    std::vector<int> index;                       // into the input views
    std::vector<std::vector<cv::Point3f>> object; // the board corners used in both images
    std::vector<std::vector<cv::Point2f>> left;   // their image points, right possibly reordered
    std::vector<std::vector<cv::Point2f>> right;
    std::vector<bool> reversed; // right order turned by 180 degrees
};

// Keeps of each pair the corners both cameras' fits kept (masks per input view, in detection
// order; a reversed right view's mask is reversed with it).
void applyCornerMasks(PairSet& set, const std::vector<std::vector<uint8_t>>& leftMask,
                      const std::vector<std::vector<uint8_t>>& rightMask) {
    for (size_t k = 0; k < set.index.size(); ++k) {
        const auto i = static_cast<size_t>(set.index[k]);
        const size_t n = set.left[k].size();
        std::vector<cv::Point3f> object;
        std::vector<cv::Point2f> l, r;
        for (size_t c = 0; c < n; ++c) {
            const bool useLeft = leftMask[i].empty() || leftMask[i][c];
            const bool useRight =
                rightMask[i].empty() || rightMask[i][set.reversed[k] ? n - 1 - c : c];
            if (useLeft && useRight) {
                object.push_back(set.object[k][c]);
                l.push_back(set.left[k][c]);
                r.push_back(set.right[k][c]);
            }
        }
        set.object[k] = std::move(object);
        set.left[k] = std::move(l);
        set.right[k] = std::move(r);
    }
}

// Chooses for each candidate pair the right-corner order (as detected, or turned by 180
// degrees) whose relative pose agrees with the most other pairs; a pair that agrees with
// neither is left out with a note.
PairSet consistentPairs(std::span<const StereoView> views, const std::vector<int>& candidates,
                        const Chessboard& board, const geometry::CameraModel& left,
                        const geometry::CameraModel& right, double maxDisagreeDeg,
                        std::vector<ViewReport>& reports, int& reordered) {
    const std::vector<cv::Point3f> object = board.objectPoints();
    struct Option {
        cv::Matx33d relative;
        bool valid = false;
    };
    std::vector<std::array<Option, 2>> options(candidates.size());
    for (size_t k = 0; k < candidates.size(); ++k) {
        const StereoView& v = views[static_cast<size_t>(candidates[k])];
        const auto Rl = boardRotation(object, v.left->corners, left);
        for (int o = 0; o < 2; ++o) {
            std::vector<cv::Point2f> corners = v.right->corners;
            if (o == 1)
                std::reverse(corners.begin(), corners.end());
            const auto Rr = boardRotation(object, corners, right);
            if (Rl && Rr)
                options[k][static_cast<size_t>(o)] = {(*Rr) * Rl->t(), true};
        }
    }
    // The reference: the option with the most pairs agreeing with it.
    size_t bestK = 0, bestO = 0;
    int bestSupport = -1;
    for (size_t k = 0; k < options.size(); ++k)
        for (size_t o = 0; o < 2; ++o) {
            if (!options[k][o].valid)
                continue;
            int support = 0;
            for (size_t j = 0; j < options.size(); ++j)
                for (size_t p = 0; p < 2; ++p)
                    if (options[j][p].valid &&
                        rotationAngleDeg(options[k][o].relative, options[j][p].relative) <
                            maxDisagreeDeg) {
                        ++support;
                        break;
                    }
            // Prefer the detected order when the support ties (then nothing is reordered).
            if (support > bestSupport || (support == bestSupport && o == 0 && bestO == 1)) {
                bestSupport = support;
                bestK = k;
                bestO = o;
            }
        }
    PairSet set;
    if (bestSupport < 0)
        return set;
    const cv::Matx33d reference = options[bestK][bestO].relative;
    for (size_t k = 0; k < options.size(); ++k) {
        const int i = candidates[k];
        double best = 1e9;
        int choice = -1;
        for (int o = 0; o < 2; ++o)
            if (options[k][static_cast<size_t>(o)].valid) {
                const double a =
                    rotationAngleDeg(options[k][static_cast<size_t>(o)].relative, reference);
                if (a < best) {
                    best = a;
                    choice = o;
                }
            }
        ViewReport& rep = reports[static_cast<size_t>(i)];
        if (choice < 0 || best > maxDisagreeDeg) {
            rep.used = false;
            rep.note = choice < 0 ? "no pose from one camera, left out"
                                  : "the two cameras' poses disagree with the other pairs by " +
                                        fixed(best, 1) +
                                        " deg (board moved between the exposures?), left out";
            continue;
        }
        const StereoView& v = views[static_cast<size_t>(i)];
        std::vector<cv::Point2f> r = v.right->corners;
        if (choice == 1) {
            std::reverse(r.begin(), r.end());
            rep.note = "right corner order turned by 180 degrees to match the left";
            ++reordered;
        }
        set.index.push_back(i);
        set.object.push_back(object);
        set.left.push_back(v.left->corners);
        set.right.push_back(std::move(r));
        set.reversed.push_back(choice == 1);
    }
    return set;
}

struct JointFit {
    geometry::CameraModel left, right;
    geometry::RigidTransform leftToRight;
    double rms = 0.0;
    PairSet pairs;
    ErrorStats epipolar;
};

Expected<JointFit> fitPairs(PairSet set, geometry::CameraModel left, geometry::CameraModel right,
                            bool refine, const StereoCalibrationParams& params,
                            std::vector<ViewReport>& reports) {
    const int minViews = std::max(3, params.camera.minViews);
    const int flags = refine ? (cv::CALIB_USE_INTRINSIC_GUESS | modelFlags(params.camera.model))
                             : cv::CALIB_FIX_INTRINSIC;
    JointFit out;
    for (;;) {
        if (static_cast<int>(set.index.size()) < minViews)
            return Error::badInput(std::to_string(set.index.size()) +
                                   " usable stereo pair(s) (board found and consistent in both "
                                   "cameras), at least " +
                                   std::to_string(minViews) + " needed");
        cv::Mat K1(left.K), K2(right.K);
        // Row vectors held in variables: stereoCalibrate may reallocate them (14 coefficients
        // for the rational model), which a temporary header would not allow.
        cv::Mat D1 = cv::Mat(left.dist, true).reshape(1, 1);
        cv::Mat D2 = cv::Mat(right.dist, true).reshape(1, 1);
        cv::Mat R, T, E, F, perView;
        try {
            out.rms = cv::stereoCalibrate(
                set.object, set.left, set.right, K1, D1, K2, D2, left.size, R, T, E, F, perView,
                flags,
                cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-6));
        } catch (const cv::Exception& e) {
            return Error::badInput("stereo calibration failed (degenerate poses?): " + e.err);
        }
        if (!std::isfinite(out.rms))
            return Error::badInput("stereo calibration diverged (degenerate poses?)");
        std::vector<double> errors(set.index.size());
        for (size_t k = 0; k < errors.size(); ++k) {
            const double e1 = perView.at<double>(static_cast<int>(k), 0);
            const double e2 = perView.at<double>(static_cast<int>(k), 1);
            errors[k] = std::sqrt(0.5 * (e1 * e1 + e2 * e2));
        }
        const double limit = std::max(params.camera.outlierMinPx,
                                      params.camera.outlierFactor * ErrorStats::of(errors).median);
        const auto worst = std::max_element(errors.begin(), errors.end());
        if (*worst > limit && static_cast<int>(set.index.size()) > minViews) {
            const size_t k = static_cast<size_t>(worst - errors.begin());
            ViewReport& rep = reports[static_cast<size_t>(set.index[k])];
            rep.used = false;
            rep.rmsPx = *worst;
            rep.note =
                "outlier: " + fixed(*worst, 3) + " px > limit " + fixed(limit, 3) + " px, left out";
            set.index.erase(set.index.begin() + static_cast<long>(k));
            set.object.erase(set.object.begin() + static_cast<long>(k));
            set.left.erase(set.left.begin() + static_cast<long>(k));
            set.right.erase(set.right.begin() + static_cast<long>(k));
            set.reversed.erase(set.reversed.begin() + static_cast<long>(k));
            continue;
        }
        for (size_t k = 0; k < errors.size(); ++k)
            reports[static_cast<size_t>(set.index[k])].rmsPx = errors[k];
        out.left = left;
        out.right = right;
        out.left.K = cv::Matx33d(K1);
        out.right.K = cv::Matx33d(K2);
        out.left.dist.assign(D1.begin<double>(), D1.end<double>());
        out.right.dist.assign(D2.begin<double>(), D2.end<double>());
        out.left.dist.resize(left.dist.size(), 0.0); // the model's coefficients, not OpenCV's 14
        out.right.dist.resize(right.dist.size(), 0.0);
        out.leftToRight.R = cv::Matx33d(R);
        out.leftToRight.t = cv::Vec3d(T);
        break;
    }
    std::vector<double> distances;
    for (size_t k = 0; k < set.index.size(); ++k) {
        const auto d =
            epipolarDistances(out.left, out.right, out.leftToRight, set.left[k], set.right[k]);
        distances.insert(distances.end(), d.begin(), d.end());
    }
    out.epipolar = ErrorStats::of(distances);
    if (cv::norm(out.leftToRight.t) <= 0.0)
        return Error::badInput("stereo calibration: the cameras have no baseline");
    out.pairs = std::move(set);
    return out;
}

std::vector<ViewReport> initialReports(std::span<const StereoView> views) {
    std::vector<ViewReport> reports(views.size());
    for (size_t i = 0; i < views.size(); ++i) {
        reports[i].name = pairName(views[i]);
        if (!views[i].left || !views[i].right) {
            reports[i].used = false;
            reports[i].note = std::string("board not found in the ") +
                              (!views[i].left && !views[i].right ? "left and right images"
                               : !views[i].left                  ? "left image"
                                                                 : "right image");
        }
    }
    return reports;
}

} // namespace

Expected<StereoCalibration> calibrateStereo(std::span<const StereoView> views,
                                            const Chessboard& board, cv::Size leftSize,
                                            cv::Size rightSize,
                                            const StereoCalibrationParams& params) {
    StereoCalibration out;
    out.pairs = initialReports(views);
    // Each camera alone, on every view where it found the board.
    std::vector<BoardView> leftViews, rightViews;
    std::vector<int> leftOf, rightOf; // input index of each camera's view
    for (size_t i = 0; i < views.size(); ++i) {
        if (views[i].left) {
            leftViews.push_back(*views[i].left);
            leftOf.push_back(static_cast<int>(i));
        }
        if (views[i].right) {
            rightViews.push_back(*views[i].right);
            rightOf.push_back(static_cast<int>(i));
        }
    }
    auto left = calibrateCamera(leftViews, board, leftSize, params.camera);
    if (!left)
        return left.error().in("left camera");
    auto right = calibrateCamera(rightViews, board, rightSize, params.camera);
    if (!right)
        return right.error().in("right camera");
    out.left = std::move(*left);
    out.right = std::move(*right);
    for (size_t k = 0; k < out.left.views.size(); ++k)
        if (!out.left.views[k].used) {
            ViewReport& rep = out.pairs[static_cast<size_t>(leftOf[k])];
            rep.used = false;
            rep.note = "left image " + out.left.views[k].note;
        }
    for (size_t k = 0; k < out.right.views.size(); ++k)
        if (!out.right.views[k].used) {
            ViewReport& rep = out.pairs[static_cast<size_t>(rightOf[k])];
            rep.note = (rep.used ? "" : rep.note + "; ") + "right image " + out.right.views[k].note;
            rep.used = false;
        }
    std::vector<int> candidates;
    for (size_t i = 0; i < views.size(); ++i)
        if (out.pairs[i].used)
            candidates.push_back(static_cast<int>(i));
    PairSet set = consistentPairs(views, candidates, board, out.left.camera, out.right.camera,
                                  params.maxPoseDisagreementDeg, out.pairs, out.reorderedPairs);
    std::vector<std::vector<uint8_t>> leftMask(views.size()), rightMask(views.size());
    for (size_t k = 0; k < leftOf.size(); ++k)
        leftMask[static_cast<size_t>(leftOf[k])] = out.left.cornerMask[k];
    for (size_t k = 0; k < rightOf.size(); ++k)
        rightMask[static_cast<size_t>(rightOf[k])] = out.right.cornerMask[k];
    applyCornerMasks(set, leftMask, rightMask);
    auto joint = fitPairs(std::move(set), out.left.camera, out.right.camera,
                          params.refineIntrinsics, params, out.pairs);
    if (!joint)
        return joint.error();
    out.rig.left = joint->left;
    out.rig.right = joint->right;
    out.rig.leftToRight = joint->leftToRight;
    out.rmsPx = joint->rms;
    out.pairsUsed = static_cast<int>(joint->pairs.index.size());
    out.epipolar = joint->epipolar;
    return out;
}

Expected<StereoExtrinsics> calibrateStereoExtrinsics(std::span<const StereoView> views,
                                                     const Chessboard& board,
                                                     const geometry::CameraModel& left,
                                                     const geometry::CameraModel& right,
                                                     const StereoCalibrationParams& params) {
    if (auto s = board.validate(); !s)
        return s.error();
    StereoExtrinsics out;
    out.pairs = initialReports(views);
    std::vector<int> candidates;
    for (size_t i = 0; i < views.size(); ++i) {
        if (!out.pairs[i].used)
            continue;
        for (const BoardView* v : {&*views[i].left, &*views[i].right})
            if (static_cast<int>(v->corners.size()) != board.cornerCount())
                return Error::badInput(v->name + ": " + std::to_string(v->corners.size()) +
                                       " corners, the board has " +
                                       std::to_string(board.cornerCount()));
        if (!views[i].left->imageSize.empty() && views[i].left->imageSize != left.size)
            return Error::badInput(views[i].left->name + ": image size differs from the left "
                                                         "camera's calibrated size");
        if (!views[i].right->imageSize.empty() && views[i].right->imageSize != right.size)
            return Error::badInput(views[i].right->name + ": image size differs from the right "
                                                          "camera's calibrated size");
        candidates.push_back(static_cast<int>(i));
    }
    int reordered = 0;
    PairSet set = consistentPairs(views, candidates, board, left, right,
                                  params.maxPoseDisagreementDeg, out.pairs, reordered);
    auto joint = fitPairs(std::move(set), left, right, false, params, out.pairs);
    if (!joint)
        return joint.error();
    out.leftToRight = joint->leftToRight;
    out.rmsPx = joint->rms;
    out.pairsUsed = static_cast<int>(joint->pairs.index.size());
    out.epipolar = joint->epipolar;
    return out;
}

} // namespace vl::calibration
