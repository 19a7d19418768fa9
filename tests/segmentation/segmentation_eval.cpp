// segmentation_eval.cpp - scores the segmentation on a data set and prints per-image and mean
// figures: the tool behind the numbers in the tests and the issue notes, and for tuning on
// training images.
//
//   segmentation_eval drive [--split training|test] [--config FILE] [--set k=v]... [--gmf]
//   segmentation_eval nir [--split train|val|all] [--config FILE] [--set k=v]... [--gmf]
//   segmentation_eval observer          (DRIVE test: 2nd observer against the 1st)
//   segmentation_eval sim --split DIR [--config FILE] [--set k=v]...
//                       (DIR holds `veinlight simulate --kind hand` captures; tune on seeds 1-10,
//                       the tests score 101-103)
//   --dump DIR writes mask / soft map per image (sim: an overlay of the true centreline,
//   ours and the rough segmentation); --quiet prints only the means.
//   sim diagnostics (environment): CONTRAST=1 centreline recall by the true vein's contrast,
//   by the distance from the nearest junction and by crowding (another vein within 1 mm),
//   STRONG=1 (with CONTRAST=1) where the strong (>= 10 %) lone veins and the 4.5-10 % ones are
//   lost, OFFSETS=1 how far the true centreline lies from ours, DIP=1 whether the image's own
//   minimum lies on the truth or on our line where ours is 2-6 px off, BRANCHES=1 one line per
//   branch, IUWT_TOP=q the plain IUWT threshold at the top q of the hand, SHADING=1 each view's
//   shading from the capture's own skin scan divided out (as the device does once the skin is
//   scanned; captures need gray/), ORACLE=1 how far the image itself lets a centre estimator go
//   on the strong lone veins (oracleCentres, below; also by the distance from the nearest
//   junction).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "daemon/config/config_loader.h"
#include "hal/sim/truth_files.h"
#include "pipeline/segmentation/gaussian_matched_filter.h"
#include "pipeline/segmentation/line_profile.h"
#include "pipeline/segmentation/segmenter.h"
#include "tests/segmentation/eval_data.h"
#include "tests/segmentation/scan_shading.h"
#include "tests/segmentation/segmentation_metrics.h"
#include "tests/support/test_support.h"

namespace fs = std::filesystem;
using namespace vl::segmentation;

namespace {

// Whether point k of vein vi has another vein's surface within gapMm of its own surface, away
// (> 6 mm) from every junction, where a branch necessarily touches its parent.
bool crowdedAt(const std::vector<vl::sim::TrueVein>& veins, size_t vi, size_t k, double gapMm) {
    const cv::Vec3d p = veins[vi].points[k];
    for (const auto& v : veins)
        if (v.parent >= 0 && !v.points.empty() && cv::norm(p - v.points.front()) < 6.0)
            return false;
    for (size_t j = 0; j < veins.size(); ++j) {
        if (j == vi)
            continue;
        for (size_t m = 0; m < veins[j].points.size(); ++m)
            if (cv::norm(p - veins[j].points[m]) - veins[vi].radiusMm[k] - veins[j].radiusMm[m] <
                gapMm)
                return true;
    }
    return false;
}

// Distance (mm) from vein vi's point k to the nearest junction (a branch's first point, on
// its parent), and the band of it the diagnostics report: 0-3, 3-6, 6-10, >= 10 mm.
double junctionDistanceMm(const std::vector<vl::sim::TrueVein>& veins, size_t vi, size_t k) {
    const cv::Vec3d p = veins[vi].points[k];
    double best = std::numeric_limits<double>::infinity();
    for (const auto& v : veins)
        if (v.parent >= 0 && !v.points.empty())
            best = std::min(best, cv::norm(p - v.points.front()));
    return best;
}
int junctionBand(double mm) {
    return mm < 3 ? 0 : mm < 6 ? 1 : mm < 10 ? 2 : 3;
}
constexpr const char* kJunctionBands[] = {"0-3 mm", "3-6 mm", "6-10 mm", ">= 10 mm"};

// DIP=1: where our centreline runs 2-6 px from the true one, is that the segmenter's error or
// the image's? Along the true normal (+-8 px) the image's own minimum (Gaussian sigma 1.5 px)
// is found and compared with the true centre and with our line. counts[0] image minimum at the
// truth, [1] at our line with another true vein within 20 px (merged bands), [2] at our line
// with no vein near (shading), [3] elsewhere.
void classifyOffsets(const cv::Mat1b& nir, const cv::Mat1b& lines, const cv::Mat1f& distToOurs,
                     const vl::sim::ViewCentrelines& truth, std::array<double, 4>& counts) {
    cv::Mat1f smooth;
    nir.convertTo(smooth, CV_32F);
    cv::GaussianBlur(smooth, smooth, cv::Size(), 1.5);
    const auto inside = [&](cv::Point p) {
        return p.x >= 0 && p.y >= 0 && p.x < nir.cols && p.y < nir.rows;
    };
    for (size_t vi = 0; vi < truth.size(); ++vi) {
        const auto& line = truth[vi];
        for (size_t k = 2; k + 2 < line.size(); ++k) {
            if (!line[k] || !line[k - 2] || !line[k + 2])
                continue;
            const cv::Point2d q = *line[k];
            const cv::Point pq(cvRound(q.x), cvRound(q.y));
            if (!inside(pq) || distToOurs(pq) <= 2 || distToOurs(pq) > 6)
                continue;
            const cv::Point2d t = *line[k + 2] - *line[k - 2];
            const double len = std::hypot(t.x, t.y);
            if (len < 1e-6)
                continue;
            const cv::Point2d nrm(-t.y / len, t.x / len);
            double atOurs = 1e9, atMin = 0, vmin = 1e30;
            for (double s = -8; s <= 8; s += 0.5) {
                const cv::Point p(cvRound(q.x + s * nrm.x), cvRound(q.y + s * nrm.y));
                if (!inside(p))
                    continue;
                if (lines(p) && std::abs(s) < std::abs(atOurs))
                    atOurs = s;
                if (smooth(p) < vmin) {
                    vmin = smooth(p);
                    atMin = s;
                }
            }
            if (std::abs(atMin) <= 1.5) {
                counts[0] += 1;
            } else if (std::abs(atMin - atOurs) <= 1.5) {
                bool near = false;
                for (size_t o = 0; o < truth.size() && !near; ++o)
                    if (o != vi)
                        for (const auto& r : truth[o])
                            if (r && std::hypot(r->x - q.x, r->y - q.y) < 20) {
                                near = true;
                                break;
                            }
                counts[near ? 1 : 2] += 1;
            } else {
                counts[3] += 1;
            }
        }
    }
}

// ORACLE=1: how far the image itself lets the segmenter's centre estimators go, on the strong
// (>= 10 %) lone veins, given the truth's place and width. At every such true centreline point:
// [0] the profile fit (fitLineCentre with the segmenter's settings `c` for that width, averaged
// over 2 * ORACLE_ALONG + 1 px along the line, default its profile_fit_along_px) started
// on the truth stays within 2 px of it; [1] started 3 px off (either side, half each) it ends
// within 2 px; [2] the image's darkest point along the normal within +-width/2 (Gaussian 1.5 px)
// lies within 2 px; [3] the midpoint of the steepest descent and ascent across the line (the
// edges) lies within 2 px; [4] the points counted; [5 + b] of them in junction band b
// (junctionBand), [9 + b] of those where [0] holds.
using OracleCounts = std::array<double, 13>;
void oracleCentres(const cv::Mat& nir, const std::vector<vl::sim::TrueVein>& veins,
                   const vl::sim::ViewCentrelines& truth,
                   const vl::segmentation::CenterlineParams& c, OracleCounts& counts) {
    cv::Mat1f smooth;
    nir.convertTo(smooth, CV_32F);
    cv::GaussianBlur(smooth, smooth, cv::Size(), 1.5);
    const auto inside = [&](cv::Point2d p) {
        return p.x >= 0 && p.y >= 0 && p.x < nir.cols - 1 && p.y < nir.rows - 1;
    };
    const auto value = [&](cv::Point2d p) { return smooth(cvRound(p.y), cvRound(p.x)); };
    const char* along = std::getenv("ORACLE_ALONG");
    const int alongHalf = along ? std::clamp(std::atoi(along), 0, 16) : c.profileFitAlongPx;
    for (size_t vi = 0; vi < truth.size() && vi < veins.size(); ++vi) {
        const auto& line = truth[vi];
        for (size_t k = 2; k + 2 < line.size(); ++k) {
            if (!line[k] || !line[k - 2] || !line[k + 2] || veins[vi].contrast[k] < 0.1 ||
                crowdedAt(veins, vi, k, 1.0))
                continue;
            const cv::Point2d q = *line[k];
            const cv::Point2d t = *line[k + 2] - *line[k - 2];
            const double len = std::hypot(t.x, t.y);
            if (!inside(q) || len < 1e-6)
                continue;
            const cv::Point2d nrm(-t.y / len, t.x / len);
            const auto at = [&](double s) { return q + s * nrm; };
            // The vein's true diameter in px (its radius at the local scale of its projection):
            // the visible mask's run across q, used until 2026-12-24, spans both veins near a
            // junction, and a dip fitted that wide is pulled to the branch beside (0.75 -> 0.80
            // of these points within 2 px on hands 11-16, with the shading).
            const double mm = cv::norm(veins[vi].points[k + 2] - veins[vi].points[k - 2]);
            if (mm < 1e-9)
                continue;
            const float width =
                static_cast<float>(std::max(4.0, 2.0 * veins[vi].radiusMm[k] * len / mm));
            LineCentreSettings cs; // as Segmenter::fitCentres sets it for a point of this width
            cs.maxShift = static_cast<float>(c.profileFitMaxShiftPx);
            cs.alongHalf = alongHalf;
            cs.reach = std::clamp(static_cast<int>(std::lround(1.5f * width)), 8, 32);
            const float sigma = std::max(1.5f, width / 2.355f);
            const cv::Point2f qf(static_cast<float>(q.x), static_cast<float>(q.y));
            const cv::Point2f nf(static_cast<float>(nrm.x), static_cast<float>(nrm.y));
            float sh = 0.f;
            counts[4] += 1;
            const int band = junctionBand(junctionDistanceMm(veins, vi, k));
            counts[5 + band] += 1;
            if (fitLineCentre(nir, qf, nf, sigma, cs, sh) && std::abs(sh) <= 2.f) {
                counts[0] += 1;
                counts[9 + band] += 1;
            }
            for (const float start : {-3.f, 3.f})
                if (fitLineCentre(nir, qf + start * nf, nf, sigma, cs, sh) &&
                    std::abs(start + sh) <= 2.f)
                    counts[1] += 0.5;
            double atMin = 0, vmin = 1e30;
            for (double s = -0.5 * width; s <= 0.5 * width; s += 0.5)
                if (inside(at(s)) && value(at(s)) < vmin) {
                    vmin = value(at(s));
                    atMin = s;
                }
            counts[2] += std::abs(atMin) <= 2.0 ? 1 : 0;
            double gMin = 1e30, gMax = -1e30, edgeIn = 0, edgeOut = 0;
            for (double s = -width; s <= width; s += 0.5) {
                if (!inside(at(s - 1)) || !inside(at(s + 1)))
                    continue;
                const double g = value(at(s + 1)) - value(at(s - 1));
                if (s <= 2 && g < gMin) {
                    gMin = g;
                    edgeIn = s;
                }
                if (s >= -2 && g > gMax) {
                    gMax = g;
                    edgeOut = s;
                }
            }
            counts[3] += std::abs(0.5 * (edgeIn + edgeOut)) <= 2.0 ? 1 : 0;
        }
    }
}

struct Options {
    std::string dataset;
    std::string split;
    std::string config;
    std::vector<vl::config::Override> overrides;
    bool gmf = false;
    bool quiet = false;
    std::string dump;
};

int usage() {
    std::fprintf(stderr, "usage: segmentation_eval drive|nir|observer [--split S] [--config F] "
                         "[--set section.key=v]... [--gmf] [--dump DIR] [--quiet]\n");
    return 2;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2)
        return usage();
    Options o;
    o.dataset = argv[1];
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        const auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
        if (a == "--split")
            o.split = next();
        else if (a == "--config")
            o.config = next();
        else if (a == "--set") {
            auto ov = vl::config::parseOverride(next());
            if (!ov) {
                std::fprintf(stderr, "%s\n", ov.error().message.c_str());
                return 2;
            }
            o.overrides.push_back(*ov);
        } else if (a == "--gmf")
            o.gmf = true;
        else if (a == "--quiet")
            o.quiet = true;
        else if (a == "--dump")
            o.dump = next();
        else
            return usage();
    }
    const auto report = o.config.empty() ? vl::config::loadConfigText("", "defaults", o.overrides)
                                         : vl::config::loadConfig(o.config, o.overrides);
    if (!report.ok()) {
        std::fprintf(stderr, "%s\n", report.errors[0].c_str());
        return 2;
    }
    const SegmentationParams params = report.config.segmentation;
    if (!o.dump.empty())
        fs::create_directories(o.dump);

    if (o.dataset == "drive" || o.dataset == "observer") {
        const std::string split =
            o.dataset == "observer" ? "test" : (o.split.empty() ? "training" : o.split);
        const auto images = vl::segmentation::eval::loadDrive(split);
        if (images.empty()) {
            std::fprintf(stderr, "DRIVE not found under %s\n",
                         vl::test::sharedDataDir().string().c_str());
            return 1;
        }
        double acc = 0, se = 0, sp = 0, auc = 0, ms = 0;
        double err[5] = {};
        Segmenter seg(params);
        for (const auto& im : images) {
            metrics::BinaryScores s;
            double a = 0;
            const auto t0 = std::chrono::steady_clock::now();
            if (o.dataset == "observer") {
                s = metrics::compare(im.second, im.manual, im.fov);
                cv::Mat1f second;
                im.second.convertTo(second, CV_32F);
                a = metrics::auc(second, im.manual, im.fov); // binary: (Se + Sp) / 2
            } else if (o.gmf) {
                GaussianMatchedFilter gmf;
                GmfResult r;
                if (auto st = gmf.run(im.green, im.fov, params, r); !st) {
                    std::fprintf(stderr, "%s\n", st.error().message.c_str());
                    return 1;
                }
                s = metrics::compare(r.mask, im.manual, im.fov);
                a = metrics::auc(r.response, im.manual, im.fov);
            } else {
                SegmentationResult r;
                if (auto st = seg.run(im.green, im.fov, r, {true, true}); !st) {
                    std::fprintf(stderr, "%s\n", st.error().message.c_str());
                    return 1;
                }
                s = metrics::compare(r.mask, im.manual, im.fov);
                a = metrics::auc(r.vesselness, im.manual, im.fov);
                {
                    // error breakdown: near (<= 2 px from the other's boundary) vs far
                    cv::Mat1f dm, dt;
                    cv::distanceTransform(r.mask == 0, dm, cv::DIST_L2, 3);
                    cv::distanceTransform(im.manual == 0, dt, cv::DIST_L2, 3);
                    for (int y = 0; y < im.fov.rows; ++y)
                        for (int x = 0; x < im.fov.cols; ++x) {
                            if (!im.fov(y, x))
                                continue;
                            const bool pv = r.mask(y, x), tv = im.manual(y, x);
                            if (tv && !pv)
                                (dm(y, x) <= 2 ? err[0] : err[1]) += 1;
                            if (pv && !tv)
                                (dt(y, x) <= 2 ? err[2] : err[3]) += 1;
                            err[4] += 1;
                        }
                }
                if (!o.dump.empty()) {
                    cv::imwrite(o.dump + "/" + im.name + "_mask.png", r.mask);
                    cv::Mat prob;
                    r.vesselness.convertTo(prob, CV_8U, 255);
                    cv::imwrite(o.dump + "/" + im.name + "_prob.png", prob);
                    cv::Mat3b cmp(im.green.size(), cv::Vec3b(0, 0, 0));
                    for (int y = 0; y < cmp.rows; ++y)
                        for (int x = 0; x < cmp.cols; ++x) {
                            const bool pv = r.mask(y, x), tv = im.manual(y, x);
                            const uint8_t g = im.green(y, x) / 3;
                            cmp(y, x) = pv && tv ? cv::Vec3b(255, 255, 255)
                                        : pv     ? cv::Vec3b(0, 0, 255)
                                        : tv     ? cv::Vec3b(255, 128, 0)
                                                 : cv::Vec3b(g, g, g);
                        }
                    cv::imwrite(o.dump + "/" + im.name + "_cmp.png", cmp);
                }
            }
            const double t =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
            if (!o.quiet)
                std::printf("%s acc %.4f se %.4f sp %.4f auc %.4f  %.0f ms\n", im.name.c_str(),
                            s.accuracy, s.sensitivity, s.specificity, a, t);
            acc += s.accuracy;
            se += s.sensitivity;
            sp += s.specificity;
            auc += a;
            ms += t;
        }
        const double n = static_cast<double>(images.size());
        std::printf("DRIVE %s (%zu images%s): acc %.4f se %.4f sp %.4f auc %.4f  (%.0f ms/image)\n",
                    split.c_str(), images.size(),
                    o.dataset == "observer" ? ", 2nd observer" : (o.gmf ? ", GMF" : ", IAS"),
                    acc / n, se / n, sp / n, auc / n, ms / n);
        if (err[4] > 0)
            std::printf("errors (share of FOV): FN near %.4f far %.4f  FP near %.4f far %.4f\n",
                        err[0] / err[4], err[1] / err[4], err[2] / err[4], err[3] / err[4]);
        return 0;
    }
    if (o.dataset == "features") {
        // AUC of the raw feature images, and accuracy when the top `q` of the FOV is vessel.
        const auto images =
            vl::segmentation::eval::loadDrive(o.split.empty() ? "training" : o.split);
        Segmenter seg(params);
        const char* names[] = {"iuwt", "ratio", "similarity", "soft"};
        double aucs[4] = {}, accs[4][5] = {};
        const double qs[5] = {0.10, 0.11, 0.12, 0.13, 0.14};
        const int erodeFov = std::getenv("ERODE_FOV") ? std::atoi(std::getenv("ERODE_FOV")) : 0;
        for (const auto& im : images) {
            SegmentationResult r;
            cv::Mat1b fov = im.fov;
            if (erodeFov > 0)
                cv::erode(im.fov, fov,
                          cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                                    cv::Size(2 * erodeFov + 1, 2 * erodeFov + 1)));
            if (!seg.run(im.green, fov, r, {true, true}))
                return 1;
            const cv::Rect roi = seg.workRoi();
            cv::Mat1f maps[4];
            for (auto& m : maps)
                m = cv::Mat1f(im.green.size(), -1e9f);
            seg.iuwtImage().copyTo(maps[0](roi));
            seg.features().ratio.copyTo(maps[1](roi));
            seg.features().similarity.copyTo(maps[2](roi));
            maps[3] = r.vesselness;
            if (!o.dump.empty()) {
                for (int k = 0; k < 4; ++k) {
                    cv::Mat1f m = maps[k].clone();
                    m.setTo(0, im.fov == 0);
                    cv::Mat u;
                    cv::normalize(m, u, 0, 255, cv::NORM_MINMAX, CV_8U, im.fov);
                    cv::imwrite(o.dump + "/" + im.name + "_" + names[k] + ".png", u);
                }
                cv::imwrite(o.dump + "/" + im.name + "_mask.png", r.mask);
                cv::Mat1b rough(im.green.size(), uint8_t{0});
                cv::Mat1b rr = seg.features().rough * 255;
                rr.copyTo(rough(roi));
                cv::imwrite(o.dump + "/" + im.name + "_rough.png", rough);
                cv::Mat3b g;
                cv::cvtColor(rough / 3, g, cv::COLOR_GRAY2BGR);
                for (const auto& b : r.graph.branches) {
                    const auto pts = r.graph.pointsOf(b);
                    for (size_t i = 1; i < pts.size(); ++i)
                        cv::line(g, pts[i - 1].position, pts[i].position, cv::Scalar(0, 255, 0));
                }
                for (const auto& n : r.graph.nodes)
                    g(cvRound(n.position.y), cvRound(n.position.x)) =
                        n.kind == NodeKind::End ? cv::Vec3b(0, 0, 255) : cv::Vec3b(255, 0, 0);
                cv::imwrite(o.dump + "/" + im.name + "_graph.png", g);
            }
            for (int k = 0; k < 4; ++k) {
                aucs[k] += metrics::auc(maps[k], im.manual, im.fov);
                std::vector<float> v;
                for (int y = 0; y < im.fov.rows; ++y)
                    for (int x = 0; x < im.fov.cols; ++x)
                        if (im.fov(y, x))
                            v.push_back(maps[k](y, x));
                std::sort(v.begin(), v.end());
                for (int j = 0; j < 5; ++j) {
                    const float t =
                        v[static_cast<size_t>((1 - qs[j]) * static_cast<double>(v.size()))];
                    accs[k][j] += metrics::compare(maps[k] > t, im.manual, im.fov).accuracy;
                }
            }
        }
        const double n = static_cast<double>(images.size());
        for (int k = 0; k < 4; ++k) {
            std::printf("%-10s auc %.4f  acc@top", names[k], aucs[k] / n);
            for (int j = 0; j < 5; ++j)
                std::printf(" %.2f:%.4f", qs[j], accs[k][j] / n);
            std::printf("\n");
        }
        return 0;
    }
    if (o.dataset == "sim") {
        // o.split: a folder holding capture directories (hand_NNN/).
        std::vector<fs::path> dirs;
        for (const auto& e : fs::directory_iterator(o.split))
            if (e.is_directory())
                dirs.push_back(e.path());
        std::sort(dirs.begin(), dirs.end());
        double dice[2] = {}, rec[2] = {}, prec[2] = {}, rec5[2] = {}, recFaint[2] = {}, ms = 0;
        std::array<double, static_cast<size_t>(Stage::kCount)> stageMs{};
        double cpuMs = 0;
        double stageRec[2][3] = {};
        double baseDice[2] = {}, baseRec[2] = {}, baseRecThin[2] = {};
        double contrastCount[5] = {}, contrastHit[5] = {}, contrastHit5[5] = {};
        double junctionCount[4] = {}, junctionHit[4] = {}, junctionHit5[4] = {};
        // ... and by crowding: [0] a vein alone, [1] another vein's surface within 1 mm of its
        // surface (away from their junctions), where the scattering blur merges the two.
        double crowdCount[2] = {}, crowdHit[2] = {};
        double strongClass[6] = {}, midClass[6] = {};
        std::array<double, 4> dipClass{};
        OracleCounts oracle{};
        int n = 0;
        Segmenter seg(params);
        for (const fs::path& d : dirs) {
            const auto views = vl::segmentation::eval::loadSimCapture(d.string());
            if (views.empty())
                continue;                     // not a simulated capture
            std::array<cv::Mat1f, 2> shading; // SHADING=1: the capture's own scan's maps
            if (std::getenv("SHADING")) {
                auto maps = vl::segmentation::eval::shadingFromScan(d);
                if (!maps) {
                    std::fprintf(stderr, "%s\n", maps.error().message.c_str());
                    return 1;
                }
                shading = *maps;
            }
            for (size_t v = 0; v < views.size(); ++v) {
                const auto& sv = views[v];
                SegmentationResult r;
                seg.reset();
                seg.setShading(shading[v]);
                timespec c0{}, c1{};
                clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
                const auto st = seg.run(sv.nir, cv::Mat(), r);
                clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
                cpuMs += 1e3 * static_cast<double>(c1.tv_sec - c0.tv_sec) +
                         1e-6 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
                if (!st) {
                    std::fprintf(stderr, "%s\n", st.error().message.c_str());
                    return 1;
                }
                const auto s = metrics::compare(r.mask, sv.veins, sv.hand);
                if (std::getenv("BRANCHES")) {
                    cv::Mat1f dv, dh;
                    cv::distanceTransform(sv.veins == 0, dv, cv::DIST_L2, 3);
                    cv::distanceTransform(sv.hand, dh, cv::DIST_L2, 3);
                    for (const auto& b : r.graph.branches) {
                        const auto pts = r.graph.pointsOf(b);
                        double tp = 0, w = 0, c = 0, sg = 0, dmin = 1e9;
                        for (const auto& q : pts) {
                            const int x = std::clamp(cvRound(q.position.x), 0, dv.cols - 1);
                            const int y = std::clamp(cvRound(q.position.y), 0, dv.rows - 1);
                            tp += dv(y, x) <= 3;
                            w += q.width;
                            c += q.contrast;
                            sg += q.strength;
                            dmin = std::min<double>(dmin, dh(y, x));
                        }
                        const double np = static_cast<double>(pts.size());
                        const cv::Point2f chord = pts.back().position - pts.front().position;
                        std::printf("BR %s %d len %.0f width %.1f contrast %.4f strength %.2f "
                                    "straight %.2f edgeDist %.0f\n",
                                    sv.name.c_str(), tp / np > 0.5 ? 1 : 0, b.length, w / np,
                                    c / np, sg / np,
                                    std::hypot(chord.x, chord.y) / std::max(1.f, b.length), dmin);
                    }
                }
                const cv::Mat1b lines = metrics::drawCenterlines(r.graph, sv.nir.size());
                const double rc = metrics::recallWithin(sv.centreline, lines, 2.0);
                if (std::getenv("CONTRAST")) {
                    // Centreline recall@2px by the true vein's peak contrast there.
                    const auto veins = vl::sim::readVeinsJson(d / "gt" / "veins.json");
                    const auto c2d = vl::sim::readCentrelinesJson(d / "gt" / "centrelines_2d.json");
                    if (veins && c2d) {
                        cv::Mat1f dl;
                        cv::distanceTransform(lines == 0, dl, cv::DIST_L2, cv::DIST_MASK_PRECISE);
                        const double edges[] = {0.02, 0.03, 0.045, 0.07, 0.1, 1e9};
                        for (size_t vi = 0; vi < veins->size(); ++vi)
                            for (size_t k = 0; k < (*veins)[vi].points.size(); ++k) {
                                const auto& q = (*c2d)[v][vi][k];
                                if (!q)
                                    continue;
                                const int x = cvRound(q->x), y = cvRound(q->y);
                                if (x < 0 || y < 0 || x >= dl.cols || y >= dl.rows)
                                    continue;
                                const double c = (*veins)[vi].contrast[k];
                                size_t b = 0;
                                while (b + 2 < std::size(edges) && c >= edges[b + 1])
                                    ++b;
                                contrastCount[b] += 1;
                                const int jb = junctionBand(junctionDistanceMm(*veins, vi, k));
                                junctionCount[jb] += 1;
                                junctionHit[jb] += dl(y, x) <= 2 ? 1 : 0;
                                junctionHit5[jb] += dl(y, x) <= 5 ? 1 : 0;
                                contrastHit[b] += dl(y, x) <= 2 ? 1 : 0;
                                contrastHit5[b] += dl(y, x) <= 5 ? 1 : 0;
                                const int crowd = crowdedAt(*veins, vi, k, 1.0) ? 1 : 0;
                                if (std::getenv("STRONG") && (c >= 0.1 ? !crowd : c >= 0.045)) {
                                    // Where the strong, lone veins and the 4.5-10 % ones are
                                    // lost ("weak": above the gap repair's low threshold,
                                    // below the rough one).
                                    const auto lowThreshold =
                                        static_cast<float>(params.hessian.lowThreshold);
                                    const int f = params.downsample;
                                    const cv::Rect roi = seg.workRoi();
                                    const int wx = x / f - roi.x, wy = y / f - roi.y;
                                    float ratio = -1e9f;
                                    bool rough = false, analysed = false;
                                    for (int dy = -1; dy <= 1; ++dy)
                                        for (int dx = -1; dx <= 1; ++dx) {
                                            const int xx = wx + dx, yy = wy + dy;
                                            if (xx < 0 || yy < 0 || xx >= roi.width ||
                                                yy >= roi.height)
                                                continue;
                                            ratio = std::max(ratio, seg.features().ratio(yy, xx));
                                            rough |= seg.features().rough(yy, xx) != 0;
                                            analysed |=
                                                seg.workAnalysis()(yy + roi.y, xx + roi.x) != 0;
                                        }
                                    const int cls = dl(y, x) <= 2          ? 0
                                                    : dl(y, x) <= 6        ? 1
                                                    : !analysed            ? 2
                                                    : rough                ? 3
                                                    : ratio > lowThreshold ? 4
                                                                           : 5;
                                    (c >= 0.1 ? strongClass : midClass)[cls] += 1;
                                }
                                crowdCount[crowd] += 1;
                                crowdHit[crowd] += dl(y, x) <= 2 ? 1 : 0;
                            }
                    }
                }
                if (std::getenv("DIP")) {
                    const auto c2d = vl::sim::readCentrelinesJson(d / "gt" / "centrelines_2d.json");
                    if (c2d) {
                        cv::Mat1f dl;
                        cv::distanceTransform(lines == 0, dl, cv::DIST_L2, cv::DIST_MASK_PRECISE);
                        classifyOffsets(sv.nir, lines, dl, (*c2d)[v], dipClass);
                    }
                }
                if (std::getenv("ORACLE")) {
                    const auto veins = vl::sim::readVeinsJson(d / "gt" / "veins.json");
                    const auto c2d = vl::sim::readCentrelinesJson(d / "gt" / "centrelines_2d.json");
                    if (veins && c2d) {
                        // With SHADING=1, on the frame the segmenter saw (the shading out).
                        cv::Mat seen = sv.nir;
                        if (!shading[v].empty()) {
                            cv::Mat1f f;
                            sv.nir.convertTo(f, CV_32F, 1.0 / 255.0);
                            seen = f / shading[v];
                        }
                        oracleCentres(seen, *veins, (*c2d)[v], params.centerline, oracle);
                    }
                }
                if (std::getenv("OFFSETS")) {
                    // How far the true centreline lies from ours where ours is near (< 10 px).
                    cv::Mat1f dl;
                    cv::distanceTransform(lines == 0, dl, cv::DIST_L2, cv::DIST_MASK_PRECISE);
                    std::vector<float> off;
                    for (int y = 0; y < dl.rows; ++y)
                        for (int x = 0; x < dl.cols; ++x)
                            if (sv.centreline.at<uint8_t>(y, x) && dl(y, x) < 10)
                                off.push_back(dl(y, x));
                    std::sort(off.begin(), off.end());
                    if (!off.empty())
                        std::printf("OFF %s n %zu q25 %.1f q50 %.1f q75 %.1f q90 %.1f\n",
                                    sv.name.c_str(), off.size(), off[off.size() / 4],
                                    off[off.size() / 2], off[3 * off.size() / 4],
                                    off[9 * off.size() / 10]);
                }
                if (!o.dump.empty()) {
                    // A picture to look at: the camera image, the true centreline (green), ours
                    // (red; yellow where they coincide) and the rough segmentation (blue tint).
                    cv::Mat3b vis;
                    cv::cvtColor(sv.nir, vis, cv::COLOR_GRAY2BGR);
                    const int f = params.downsample;
                    const cv::Rect roi = seg.workRoi();
                    for (int y = 0; y < vis.rows; ++y)
                        for (int x = 0; x < vis.cols; ++x) {
                            cv::Vec3b& px = vis(y, x);
                            const int wx = x / f - roi.x, wy = y / f - roi.y;
                            if (wx >= 0 && wy >= 0 && wx < roi.width && wy < roi.height &&
                                seg.features().rough(wy, wx))
                                px[0] = static_cast<uint8_t>(std::min(255, px[0] + 60));
                            const bool t = sv.centreline.at<uint8_t>(y, x) != 0;
                            const bool m = lines(y, x) != 0;
                            if (t || m)
                                px = cv::Vec3b(0, t ? 255 : 0, m ? 255 : 0);
                        }
                    std::string name = sv.name;
                    std::replace(name.begin(), name.end(), '/', '_');
                    cv::imwrite(o.dump + "/" + name + "_vis.png", vis);
                }
                const double pr = metrics::recallWithin(lines, sv.centreline, 2.0, sv.hand);
                rec5[v] += metrics::recallWithin(sv.centreline, lines, 5.0);
                {
                    // Where is recall lost? The rough segmentation, the analysed area, the mask.
                    cv::Mat1b roughFull(sv.nir.size(), uint8_t{0}), area(sv.nir.size(), uint8_t{0});
                    const int f = params.downsample;
                    const cv::Rect roi = seg.workRoi();
                    for (int y = 0; y < roughFull.rows; ++y)
                        for (int x = 0; x < roughFull.cols; ++x) {
                            const int wx = x / f - roi.x, wy = y / f - roi.y;
                            if (wx >= 0 && wy >= 0 && wx < roi.width && wy < roi.height)
                                roughFull(y, x) = seg.features().rough(wy, wx) ? 255 : 0;
                            const int ax = std::min(x / f, seg.workAnalysis().cols - 1),
                                      ay = std::min(y / f, seg.workAnalysis().rows - 1);
                            area(y, x) = seg.workAnalysis()(ay, ax) ? 255 : 0;
                        }
                    stageRec[v][0] += metrics::recallWithin(sv.centreline, area, 0.0);
                    if (const char* q = std::getenv("IUWT_TOP")) {
                        // Baseline: the IUWT image thresholded at its top q inside the hand.
                        cv::Mat1f iu(sv.nir.size(), -1e9f);
                        const cv::Mat1f wi = seg.iuwtImage();
                        for (int y = 0; y < iu.rows; ++y)
                            for (int x = 0; x < iu.cols; ++x) {
                                const int wx = x / f - roi.x, wy = y / f - roi.y;
                                if (wx >= 0 && wy >= 0 && wx < roi.width && wy < roi.height &&
                                    sv.hand(y, x))
                                    iu(y, x) = wi(wy, wx);
                            }
                        std::vector<float> vals;
                        for (int y = 0; y < iu.rows; y += 2)
                            for (int x = 0; x < iu.cols; x += 2)
                                if (sv.hand(y, x))
                                    vals.push_back(iu(y, x));
                        std::sort(vals.begin(), vals.end());
                        const float t = vals[static_cast<size_t>((1.0 - std::atof(q)) *
                                                                 static_cast<double>(vals.size()))];
                        const cv::Mat1b base = iu > t;
                        baseDice[v] += metrics::compare(base, sv.veins, sv.hand).dice;
                        baseRec[v] += metrics::recallWithin(sv.centreline, base, 2.0);
                        baseRecThin[v] +=
                            metrics::recallWithin(sv.centreline, metrics::centerlineOf(base), 2.0);
                    }
                    stageRec[v][1] += metrics::recallWithin(sv.centreline, roughFull, 2.0);
                    stageRec[v][2] += metrics::recallWithin(sv.centreline, r.mask, 2.0);
                }
                if (!o.quiet)
                    std::printf(
                        "%-16s dice %.3f  centreline recall@2px %.3f precision@2px %.3f  %.1f ms\n",
                        sv.name.c_str(), s.dice, rc, pr, r.timing.totalMs);
                for (size_t k = 0; k < stageMs.size(); ++k)
                    stageMs[k] += r.timing.ms[k];
                dice[v] += s.dice;
                rec[v] += rc;
                prec[v] += pr;
                recFaint[v] += metrics::recallWithin(
                    sv.centreline, metrics::drawCenterlines(r.graph, sv.nir.size(), true), 2.0);
                ms += r.timing.totalMs;
                if (!o.dump.empty()) {
                    cv::Mat3b vis;
                    cv::cvtColor(sv.nir, vis, cv::COLOR_GRAY2BGR);
                    for (int y = 0; y < vis.rows; ++y)
                        for (int x = 0; x < vis.cols; ++x) {
                            const bool pv = r.mask(y, x), tv = sv.veins(y, x);
                            if (pv && !tv)
                                vis(y, x) = cv::Vec3b(0, 0, 200);
                            if (!pv && tv)
                                vis(y, x) = cv::Vec3b(200, 100, 0);
                            if (pv && tv)
                                vis(y, x) = cv::Vec3b(200, 200, 200);
                        }
                    vis.setTo(cv::Scalar(0, 255, 0), lines);
                    vis.setTo(cv::Scalar(0, 255, 255), sv.centreline);
                    std::string name = sv.name;
                    std::replace(name.begin(), name.end(), '/', '_');
                    cv::imwrite(o.dump + "/" + name + ".png", vis);
                }
            }
            ++n;
        }
        for (int v = 0; v < 2; ++v)
            std::printf("sim %s (%d captures): dice %.3f  centreline recall@2px %.3f  "
                        "precision@2px %.3f  (recall@5px %.3f)\n",
                        v == 0 ? "left " : "right", n, dice[v] / n, rec[v] / n, prec[v] / n,
                        rec5[v] / n);
        for (int v = 0; v < 2; ++v)
            std::printf("  %s: centreline recall@2px with the faint branches %.3f\n",
                        v == 0 ? "left " : "right", recFaint[v] / n);
        for (int v = 0; v < 2; ++v)
            std::printf("  %s: true centreline in the analysed area %.3f, within 2 px of the rough "
                        "segmentation %.3f, of the mask %.3f\n",
                        v == 0 ? "left " : "right", stageRec[v][0] / n, stageRec[v][1] / n,
                        stageRec[v][2] / n);
        if (std::getenv("IUWT_TOP"))
            for (int v = 0; v < 2; ++v)
                std::printf("  plain IUWT top %s: dice %.3f, centreline recall@2px of the mask "
                            "%.3f, of its thinning %.3f\n",
                            std::getenv("IUWT_TOP"), baseDice[v] / n, baseRec[v] / n,
                            baseRecThin[v] / n);
        if (std::getenv("DIP")) {
            const double total =
                std::max(1.0, dipClass[0] + dipClass[1] + dipClass[2] + dipClass[3]);
            std::printf("  true centreline 2-6 px from ours (%.0f points): the image's minimum at "
                        "the truth %.3f, at ours with another vein within 20 px %.3f, at ours "
                        "alone %.3f, elsewhere %.3f\n",
                        dipClass[0] + dipClass[1] + dipClass[2] + dipClass[3], dipClass[0] / total,
                        dipClass[1] / total, dipClass[2] / total, dipClass[3] / total);
        }
        if (std::getenv("ORACLE")) {
            const double total = std::max(1.0, oracle[4]);
            std::printf("  strong lone veins (%.0f true points), within 2 px of the truth: the "
                        "profile fit started on it %.3f, started 3 px off %.3f; the image's "
                        "darkest point %.3f; the edges' midpoint %.3f\n",
                        oracle[4], oracle[0] / total, oracle[1] / total, oracle[2] / total,
                        oracle[3] / total);
            for (int b = 0; b < 4; ++b)
                std::printf("    %-8s from the nearest junction: %5.0f points, the profile fit "
                            "started on the truth %.3f\n",
                            kJunctionBands[b], oracle[5 + b],
                            oracle[9 + b] / std::max(1.0, oracle[5 + b]));
        }
        if (std::getenv("CONTRAST")) {
            for (int b = 0; b < 4; ++b)
                std::printf("  from the nearest junction %-8s: %5.0f true points, recall@2px %.3f "
                            "@5px %.3f\n",
                            kJunctionBands[b], junctionCount[b],
                            junctionHit[b] / std::max(1.0, junctionCount[b]),
                            junctionHit5[b] / std::max(1.0, junctionCount[b]));
            const char* bands[] = {"2-3 %", "3-4.5 %", "4.5-7 %", "7-10 %", ">= 10 %"};
            for (int b = 0; b < 5; ++b)
                std::printf("  contrast %-8s: %5.0f true points, recall@2px %.3f @5px %.3f\n",
                            bands[b], contrastCount[b],
                            contrastHit[b] / std::max(1.0, contrastCount[b]),
                            contrastHit5[b] / std::max(1.0, contrastCount[b]));
            if (std::getenv("STRONG")) {
                const char* what[] = {"found (2 px)",   "found 2-6 px off", "not analysed",
                                      "rough, no line", "weak (low-thr)",   "no response"};
                double total = 0;
                for (double c : strongClass)
                    total += c;
                double midTotal = 0;
                for (double c : midClass)
                    midTotal += c;
                for (int c = 0; c < 6; ++c)
                    std::printf(
                        "  strong lone veins, %-17s: %.3f   veins of 4.5-10 %% contrast %.3f\n",
                        what[c], strongClass[c] / std::max(1.0, total),
                        midClass[c] / std::max(1.0, midTotal));
            }
            for (int c = 0; c < 2; ++c)
                std::printf("  %-17s: %5.0f true points, recall@2px %.3f\n",
                            c ? "crowded (< 1 mm)" : "alone", crowdCount[c],
                            crowdHit[c] / std::max(1.0, crowdCount[c]));
        }
        std::printf("mean segmentation time %.2f ms (thread CPU %.2f ms):", ms / (2.0 * n),
                    cpuMs / (2.0 * n));
        for (size_t k = 0; k < stageMs.size(); ++k)
            std::printf(" %s %.2f", stageName(static_cast<Stage>(k)), stageMs[k] / (2.0 * n));
        std::printf("\n");
        return 0;
    }
    if (o.dataset == "nir") {
        const auto images =
            vl::segmentation::eval::loadNirForearms(o.split.empty() ? "all" : o.split);
        if (images.empty()) {
            std::fprintf(stderr, "veincv_nir_forearm not found\n");
            return 1;
        }
        double recall = 0, precision = 0, area = 0;
        Segmenter seg(params);
        for (const auto& im : images) {
            cv::Mat1b mask;
            if (o.gmf) {
                GaussianMatchedFilter gmf;
                GmfResult r;
                if (auto st = gmf.run(im.gray, cv::Mat(), params, r); !st)
                    return 1;
                mask = r.mask;
            } else {
                SegmentationResult r;
                seg.reset();
                if (auto st = seg.run(im.gray, cv::Mat(), r); !st) {
                    std::fprintf(stderr, "%s\n", st.error().message.c_str());
                    return 1;
                }
                mask = r.mask;
            }
            const cv::Mat1b ref = metrics::centerlineOf(im.lines);
            const double rc = metrics::recallWithin(ref, mask, 5.0);
            const double pr = metrics::recallWithin(metrics::centerlineOf(mask), im.lines, 5.0);
            const double ar =
                static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
            if (!o.quiet)
                std::printf("%-40s recall %.3f precision %.3f area %.3f\n", im.name.c_str(), rc, pr,
                            ar);
            if (!o.dump.empty()) {
                cv::Mat3b vis;
                cv::cvtColor(im.gray, vis, cv::COLOR_GRAY2BGR);
                vis.setTo(cv::Scalar(0, 0, 255), mask);
                vis.setTo(cv::Scalar(0, 255, 0), ref);
                cv::imwrite(o.dump + "/" + im.name + ".png", vis);
            }
            recall += rc;
            precision += pr;
            area += ar;
        }
        const double n = static_cast<double>(images.size());
        std::printf("NIR forearms %s (%zu images, %s): recall@5px %.3f  precision@5px %.3f  "
                    "mask area %.3f\n",
                    o.split.empty() ? "all" : o.split.c_str(), images.size(), o.gmf ? "GMF" : "IAS",
                    recall / n, precision / n, area / n);
        return 0;
    }
    return usage();
}
