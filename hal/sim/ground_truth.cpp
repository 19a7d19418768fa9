// ground_truth.cpp
#include "hal/sim/ground_truth.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "hal/io/calib_file.h"
#include "hal/sim/frame_truth.h"
#include "hal/sim/scene.h"
#include "hal/sim/scene_intersector.h"

namespace vl::sim {

namespace fs = std::filesystem;
using geometry::RigidTransform;
using nlohmann::json;

namespace {

bool close(const cv::Matx33d& a, const cv::Matx33d& b, double tol) {
    for (int i = 0; i < 9; ++i)
        if (std::abs(a.val[i] - b.val[i]) > tol * (1 + std::abs(b.val[i])))
            return false;
    return true;
}

bool sameCamera(const geometry::CameraModel& a, const geometry::CameraModel& b) {
    if (a.size != b.size || !close(a.K, b.K, 1e-9) || a.dist.size() != b.dist.size())
        return false;
    for (size_t i = 0; i < a.dist.size(); ++i)
        if (std::abs(a.dist[i] - b.dist[i]) > 1e-9)
            return false;
    return true;
}

bool sameTransform(const RigidTransform& a, const RigidTransform& b) {
    return close(a.R, b.R, 1e-9) && cv::norm(a.t - b.t) < 1e-6;
}

Expected<cv::Size> sizeFrom(const json& j, const char* key, const std::string& file) {
    try {
        const auto v = j.at(key).get<std::vector<int>>();
        if (v.size() == 2 && v[0] > 0 && v[1] > 0)
            return cv::Size(v[0], v[1]);
    } catch (const json::exception&) {
    }
    return Error::badInput(file + ": '" + key + "' must be [width, height]");
}

} // namespace

Expected<GroundTruth> GroundTruth::load(const fs::path& capture) {
    GroundTruth gt;
    gt.root_ = capture / "gt";
    const fs::path scenePath = gt.root_ / "scene.json";
    const std::string file = scenePath.string();
    std::ifstream in(scenePath);
    if (!in)
        return Error::badInput(file + ": cannot open (not a simulated capture?)");
    std::stringstream text;
    text << in.rdbuf();
    const json j = json::parse(text.str(), nullptr, false);
    if (j.is_discarded() || !j.is_object())
        return Error::badInput(file + ": not valid JSON");
    try {
        if (j.at("version").get<int>() != kSimulatorVersion)
            return Error::badInput(file + ": written by simulator version " +
                                   std::to_string(j.at("version").get<int>()) + ", this build is " +
                                   std::to_string(kSimulatorVersion) + "; render it again");
        auto kind = parseCaptureKind(j.at("kind").get<std::string>());
        if (!kind)
            return kind.error().in(file);
        gt.kind_ = *kind;
        gt.seed_ = j.at("seed").get<uint64_t>();
        gt.floor_ = j.at("visibility_floor").get<double>();
        auto cam = sizeFrom(j, "camera_size", file);
        if (!cam)
            return cam.error();
        auto proj = sizeFrom(j, "projector_size", file);
        if (!proj)
            return proj.error();
        SceneOptions so;
        so.cameraSize = *cam;
        so.projectorSize = *proj;
        so.planeTiltDeg = j.at("tilt_deg").get<double>();
        so.planeAzimuthDeg = j.at("tilt_azimuth_deg").get<double>();
        if (j.contains("without")) {
            auto without = parseSceneAblation(j.at("without").get<std::string>());
            if (!without)
                return without.error().in(file);
            so.without = *without;
        }
        if (j.contains("hand_turn_deg"))
            so.handTurnDeg = j.at("hand_turn_deg").get<double>();
        gt.without_ = so.without;
        auto scene = std::make_shared<Scene>(
            gt.kind_ == CaptureKind::Hand    ? makeHandScene(gt.seed_, so)
            : gt.kind_ == CaptureKind::Plane ? makePlaneScene(gt.seed_, so)
                                             : makeBoardScene(gt.seed_, so));
        gt.scene_ = scene;
        if (gt.kind_ == CaptureKind::Calib) {
            for (const json& p : j.at("poses")) {
                TrueBoardPose b;
                b.folder = p.at("folder").get<std::string>();
                auto t = transformFromJson(p.at("board_to_world"));
                if (!t)
                    return Error::badInput(file + ": bad board_to_world in " + b.folder);
                b.boardToWorld = *t;
                for (const char* key : {"left_corners", "right_corners", "projector_corners"}) {
                    auto& dst = std::string(key) == "left_corners"    ? b.left
                                : std::string(key) == "right_corners" ? b.right
                                                                      : b.projector;
                    for (const json& c : p.at(key))
                        dst.emplace_back(c.at(0).get<double>(), c.at(1).get<double>());
                }
                gt.boardPoses_.push_back(std::move(b));
                gt.poses_.push_back(gt.boardPoses_.back().boardToWorld);
                gt.times_.push_back(0);
            }
        } else {
            for (const json& f : j.at("frames")) {
                auto t = transformFromJson(f.at("object_to_world"));
                if (!t)
                    return Error::badInput(file + ": bad object_to_world of frame " +
                                           std::to_string(gt.poses_.size()));
                gt.poses_.push_back(*t);
                gt.times_.push_back(f.at("t_s").get<double>());
            }
        }
    } catch (const json::exception& e) {
        return Error::badInput(file + ": " + e.what());
    }
    if (gt.poses_.empty())
        return Error::badInput(file + ": no frames");

    auto rig = io::readRig(gt.root_ / "calib.yaml");
    if (!rig)
        return rig.error();
    gt.rig_ = *rig;
    const geometry::Rig& truth = gt.scene_->rig();
    if (!sameCamera(rig->left, truth.left) || !sameCamera(rig->right, truth.right) ||
        !sameTransform(rig->leftToRight, truth.leftToRight) || !rig->hasProjector() ||
        !sameCamera(*rig->projector, *truth.projector) ||
        !sameTransform(*rig->leftToProjector, *truth.leftToProjector))
        return Error::badInput((gt.root_ / "calib.yaml").string() +
                               ": does not match the scene of scene.json (edited, or another "
                               "simulator build?)");
    if (gt.kind_ == CaptureKind::Hand) {
        auto veins = readVeinsJson(gt.root_ / "veins.json");
        if (!veins)
            return veins.error();
        const auto mine = trueVeins(*gt.scene_, gt.poses_[0]);
        bool same = veins->size() == mine.size();
        for (size_t i = 0; same && i < mine.size(); ++i) {
            same = (*veins)[i].points.size() == mine[i].points.size();
            for (size_t k = 0; same && k < mine[i].points.size(); ++k)
                same = cv::norm((*veins)[i].points[k] - mine[i].points[k]) < 1e-6;
        }
        if (!same)
            return Error::badInput((gt.root_ / "veins.json").string() +
                                   ": does not match the scene of scene.json");
        auto mask = io::readImage(gt.root_ / "projector_vein_mask.png", truth.projector->size);
        if (!mask)
            return mask.error();
        gt.projectorVeins_ = *mask;
    }
    return gt;
}

std::vector<TrueVein> GroundTruth::veins(int frame) const {
    return trueVeins(*scene_, objectPose(frame));
}

Expected<cv::Mat> GroundTruth::projectorVeinMask(int frame) const {
    if (frame < 0 || frame >= frameCount())
        return Error::badInput("ground truth: no frame " + std::to_string(frame));
    if (kind_ != CaptureKind::Hand || !rig_.projector)
        return Error::badInput("ground truth: only a hand capture has a projector footprint");
    if (frame == 0)
        return projectorVeins_;
    char name[16];
    std::snprintf(name, sizeof name, "%04d", frame);
    return io::readImage(root_ / "frames" / name / "projector_vein_mask.png", rig_.projector->size);
}

Expected<ViewTruth> GroundTruth::view(io::View view, int frame) const {
    if (frame < 0 || frame >= frameCount())
        return Error::badInput("ground truth: no frame " + std::to_string(frame));
    if (kind_ == CaptureKind::Calib)
        return Error::badInput("ground truth: a calibration capture has no per-view masks");
    fs::path dir = root_; // frame 0 (also in frames/0000/ for sequences)
    if (frame > 0) {
        char name[16];
        std::snprintf(name, sizeof name, "%04d", frame);
        dir = root_ / "frames" / name;
    }
    const std::string prefix = std::string(io::viewName(view)) + "_";
    const cv::Size size = view == io::View::Left ? rig_.left.size : rig_.right.size;
    ViewTruth t;
    auto load = [&](const char* name, cv::Mat& dst) -> Status {
        auto img = io::readImage(dir / (prefix + name), size);
        if (!img)
            return img.error();
        dst = *img;
        return {};
    };
    if (auto s = load("hand_mask.png", t.handMask); !s)
        return s.error();
    if (frame == 0)
        if (auto s = load("projector_lit.png", t.projectorLit); !s)
            return s.error();
    if (kind_ == CaptureKind::Hand) {
        if (auto s = load("vein_mask.png", t.veinMask); !s)
            return s.error();
        if (auto s = load("vein_tube_mask.png", t.veinTubeMask); !s)
            return s.error();
        if (auto s = load("centreline.png", t.centreline); !s)
            return s.error();
        auto c = readCentrelinesJson(dir / "centrelines_2d.json");
        if (!c)
            return c.error();
        t.centrelines = (*c)[view == io::View::Left ? 0 : 1];
    }
    return t;
}

std::optional<SkinPoint> GroundTruth::castRay(const cv::Vec3d& origin, const cv::Vec3d& dir,
                                              int frame) const {
    const SceneIntersector world(*scene_, objectPose(frame));
    const SceneHit h = world.cast(origin, cv::normalize(dir));
    if (h.material == Material::None)
        return std::nullopt;
    SkinPoint p;
    p.point = h.point;
    p.normal = h.normal;
    p.distance = h.t;
    p.onHand = h.material == Material::Skin || h.material == Material::Plane ||
               h.material == Material::Board;
    return p;
}

std::optional<SkinPoint> GroundTruth::skinAlongPixel(io::View view, cv::Point2d pixel,
                                                     int frame) const {
    const bool left = view == io::View::Left;
    const geometry::CameraModel& cam = left ? rig_.left : rig_.right;
    const RigidTransform toWorld = left ? RigidTransform{} : rig_.leftToRight.inverse();
    return castRay(toWorld.t, toWorld.R * cam.ray(pixel), frame);
}

std::optional<SkinPoint> GroundTruth::closestSkinPoint(const cv::Vec3d& p, int frame) const {
    const RigidTransform& pose = objectPose(frame);
    const cv::Vec3d q = pose.inverse().apply(p);
    SkinPoint out;
    if (scene_->kind == SceneKind::Board) {
        out.point = pose.apply({q[0], q[1], 0});
        out.normal = pose.R * cv::Vec3d(0, 0, -1);
        out.distance = q[2];
        return out;
    }
    if (scene_->surface.empty())
        return std::nullopt;
    const cv::Vec2d uv = scene_->surface.closestUv(q);
    const SurfaceSample s = scene_->surface.sample(uv[0], uv[1]);
    const cv::Vec3d surface(uv[0], uv[1], -s.h);
    const cv::Vec3d nObj = HeightField::normalOf(s);
    out.point = pose.apply(surface);
    out.normal = pose.R * nObj;
    out.distance = -(q - surface).dot(nObj); // below the skin = against the outward normal
    out.onHand = scene_->kind != SceneKind::Hand || scene_->hand.baseHeight(uv[0], uv[1]) > 0;
    return out;
}

std::optional<cv::Point2d> GroundTruth::projectorPixel(io::View view, cv::Point2d pixel,
                                                       int frame) const {
    const auto seen = skinAlongPixel(view, pixel, frame);
    if (!seen)
        return std::nullopt;
    const geometry::CameraModel& proj = *rig_.projector;
    const RigidTransform& toProj = *rig_.leftToProjector;
    const cv::Vec3d q = toProj.apply(seen->point);
    if (q[2] <= 1)
        return std::nullopt;
    const cv::Point2d pp = proj.project(q);
    if (!proj.contains(pp))
        return std::nullopt;
    const cv::Vec3d centre = toProj.centre();
    const cv::Vec3d toPoint = seen->point - centre;
    const double dist = cv::norm(toPoint);
    if (seen->normal.dot(-toPoint) <= 0)
        return std::nullopt; // the surface faces away from the projector
    const auto first = castRay(centre, toPoint, frame);
    if (!first || first->distance < dist - 0.05)
        return std::nullopt; // in a shadow
    return pp;
}

} // namespace vl::sim
