// capture_renderer.cpp - hand, plane and calibration captures: the scene, exact per-frame view
// maps, the NIR and Gray-code images, and the ground truth files.
#include "hal/sim/capture_renderer.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <thread>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "hal/io/atomic_file.h"
#include "hal/io/capture_dir.h"
#include "hal/sim/board_poses.h"
#include "hal/sim/frame_composer.h"
#include "hal/sim/frame_truth.h"
#include "hal/sim/motion_script.h"
#include "hal/sim/scene.h"
#include "hal/sim/truth_files.h"
#include "hal/sim/view_maps.h"
#include "pipeline/structured_light/gray_code_pattern.h"

namespace vl::sim {

namespace fs = std::filesystem;
using geometry::RigidTransform;
using io::View;
using nlohmann::json;
using structured_light::GrayCodeLayout;

namespace {

constexpr View kViews[2] = {View::Left, View::Right};
constexpr double kTargetDn = 200; // auto exposure: the brightest few percent of the target

// Encodes and writes PNGs on a second thread while the next image renders.
class PngWriter {
public:
    PngWriter()
        : thread_([this] { run(); }) {}
    ~PngWriter() { (void)finish(); }
    PngWriter(const PngWriter&) = delete;
    PngWriter& operator=(const PngWriter&) = delete;

    void write(fs::path path, const cv::Mat& image) {
        std::unique_lock lock(mutex_);
        space_.wait(lock, [this] { return queue_.size() < 6; });
        queue_.push_back({std::move(path), image.clone()});
        ready_.notify_one();
    }
    Status finish() {
        {
            std::lock_guard lock(mutex_);
            done_ = true;
            ready_.notify_one();
        }
        if (thread_.joinable())
            thread_.join();
        return status_;
    }

private:
    struct Job {
        fs::path path;
        cv::Mat image;
    };
    void run() {
        for (;;) {
            Job job;
            {
                std::unique_lock lock(mutex_);
                ready_.wait(lock, [this] { return done_ || !queue_.empty(); });
                if (queue_.empty())
                    return;
                job = std::move(queue_.front());
                queue_.pop_front();
                space_.notify_one();
            }
            if (!status_)
                continue;
            if (auto s = io::writePngAtomically(job.path, job.image); !s)
                status_ = s;
        }
    }
    std::mutex mutex_;
    std::condition_variable ready_, space_;
    std::deque<Job> queue_;
    bool done_ = false;
    Status status_;
    std::thread thread_;
};

Status makeDir(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
        return Error::failed(dir.string() + ": cannot create directory: " + ec.message());
    return {};
}

Status writeText(const fs::path& path, const std::string& text) {
    return io::writeFileAtomically(path, text);
}

// The value below which `share` of the positive samples lie (every 4th pixel).
double percentile(const cv::Mat& m, double share) {
    std::vector<float> v;
    for (int y = 0; y < m.rows; y += 4) {
        const float* row = m.ptr<float>(y);
        for (int x = 0; x < m.cols; x += 4)
            if (row[x] > 0)
                v.push_back(row[x]);
    }
    if (v.empty())
        return 0;
    const auto k = static_cast<size_t>(share * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
}

uint64_t noiseSeed(uint64_t seed, uint64_t what, uint64_t index, View view) {
    return deriveSeed(deriveSeed(seed, static_cast<uint64_t>(SeedStream::Noise)),
                      what * 1000003 + index * 2 + (view == View::Left ? 0 : 1));
}

json sizeJson(cv::Size s) {
    return json::array({s.width, s.height});
}

// Per-view ground truth of one frame into `dir` (gt/ or gt/frames/NNNN/).
Status writeViewTruth(const fs::path& dir, const Scene& scene, const RigidTransform& pose,
                      const std::array<const ViewMaps*, 2>& maps, bool projectorLit) {
    if (auto s = makeDir(dir); !s)
        return s;
    const auto veins = trueVeins(scene, pose);
    std::array<ViewCentrelines, 2> centrelines;
    for (int v = 0; v < 2; ++v) {
        const View view = kViews[v];
        const std::string prefix = std::string(io::viewName(view)) + "_";
        const ViewMaps& m = *maps[static_cast<size_t>(v)];
        centrelines[static_cast<size_t>(v)] = trueCentrelines(scene, pose, view, veins);
        if (auto s = io::writePngAtomically(dir / (prefix + "hand_mask.png"), m.handMask); !s)
            return s;
        if (scene.kind == SceneKind::Hand) {
            if (auto s = io::writePngAtomically(dir / (prefix + "vein_mask.png"), m.veinMask); !s)
                return s;
            if (auto s =
                    io::writePngAtomically(dir / (prefix + "vein_tube_mask.png"), m.veinTubeMask);
                !s)
                return s;
            if (auto s = io::writePngAtomically(
                    dir / (prefix + "centreline.png"),
                    centrelineImage(m.size, centrelines[static_cast<size_t>(v)]));
                !s)
                return s;
        }
        if (projectorLit) {
            cv::Mat lit;
            cv::compare(m.projLit, 0.5, lit, cv::CMP_GE);
            if (auto s = io::writePngAtomically(dir / (prefix + "projector_lit.png"), lit); !s)
                return s;
        }
    }
    if (scene.kind == SceneKind::Hand) {
        if (auto s = writeText(dir / "veins.json",
                               formatVeinsJson(veins, scene.veins.optics().visibilityFloor));
            !s)
            return s;
        if (auto s = writeText(dir / "centrelines_2d.json",
                               formatCentrelinesJson(centrelines[0], centrelines[1]));
            !s)
            return s;
    }
    return {};
}

json sceneJson(const CaptureSpec& spec, const Scene& scene) {
    json j;
    j["generator"] = "veinlight simulator";
    j["version"] = kSimulatorVersion;
    j["kind"] = captureKindName(spec.kind);
    j["seed"] = spec.seed;
    j["camera_size"] = sizeJson(spec.cameraSize);
    j["projector_size"] = sizeJson(spec.projectorSize);
    j["tilt_deg"] = spec.tiltDeg;
    j["tilt_azimuth_deg"] = spec.tiltAzimuthDeg;
    j["pixels_per_code"] = spec.pixelsPerCode;
    if (spec.without.any()) // absent for every capture with nothing left out
        j["without"] = sceneAblationNames(spec.without);
    if (spec.handTurnDeg != 0) // absent for every capture of a hand as the seed turns it
        j["hand_turn_deg"] = spec.handTurnDeg;
    j["visibility_floor"] = scene.veins.optics().visibilityFloor;
    j["object_to_world_rest"] = transformToJson(scene.objectToWorld);
    return j;
}

Status renderHandOrPlane(const CaptureSpec& spec, const fs::path& dir) {
    SceneOptions so;
    so.cameraSize = spec.cameraSize;
    so.projectorSize = spec.projectorSize;
    so.planeTiltDeg = spec.tiltDeg;
    so.planeAzimuthDeg = spec.tiltAzimuthDeg;
    so.without = spec.without;
    so.handTurnDeg = spec.handTurnDeg;
    const Scene scene = spec.kind == CaptureKind::Hand ? makeHandScene(spec.seed, so)
                                                       : makePlaneScene(spec.seed, so);
    MotionOptions mo;
    mo.script = spec.motion;
    mo.amplitudeMm = spec.motionAmplitudeMm;
    mo.seed = deriveSeed(spec.seed, static_cast<uint64_t>(SeedStream::Motion));
    auto motion = MotionScript::make(mo);
    if (!motion)
        return motion.error();

    const Viewpoint pv = projectorViewpoint(scene);
    const ViewRays projRays(pv.model);
    std::array<Viewpoint, 2> vps{cameraViewpoint(scene, View::Left),
                                 cameraViewpoint(scene, View::Right)};
    const std::array<ViewRays, 2> rays{ViewRays(vps[0].model), ViewRays(vps[1].model)};
    const int frames = spec.writeNir ? spec.frames : 1;
    std::vector<RigidTransform> poses;
    std::vector<double> times;
    for (int k = 0; k < frames; ++k) {
        const double t = k / spec.fps;
        times.push_back(t);
        poses.push_back(scene.objectToWorld.after(motion->offset(t + 0.5 * spec.nirExposureS)));
    }
    const bool gt = spec.writeGroundTruth;

    // Frame 0's pose is the pose of the Gray-code scan too.
    ViewMapsRequest preq;
    preq.shading = false;
    preq.groundTruth = gt;
    const ViewMaps projMaps = computeViewMaps(scene, pv, projRays, poses[0], preq);
    ViewMapsRequest req;
    req.groundTruth = gt;
    req.projectorRange = &projMaps.range;
    std::array<ViewMaps, 2> maps0{computeViewMaps(scene, vps[0], rays[0], poses[0], req),
                                  computeViewMaps(scene, vps[1], rays[1], poses[0], req)};

    io::CaptureWriter writer(dir);
    io::CalibFile calib;
    calib.left = scene.rig().left;
    calib.right = scene.rig().right;
    calib.leftToRight = scene.rig().leftToRight;
    calib.projector = scene.rig().projector;
    calib.leftToProjector = scene.rig().leftToProjector;
    if (auto s = writer.writeCalib(calib); !s)
        return s;
    FrameComposer composer(spec.cameraSize, spec.projectorSize);
    PngWriter png;
    cv::Mat image;
    json framesJson = json::array();

    if (spec.writeNir) {
        if (auto s = makeDir(dir / "nir"); !s)
            return s;
        io::Capture names;
        names.root = dir;
        Illumination leds; // LEDs on, projector dark
        for (int k = 0; k < frames; ++k) {
            const bool same =
                k == 0 || (cv::norm(poses[static_cast<size_t>(k)].t - poses[0].t) < 1e-12 &&
                           cv::norm(poses[static_cast<size_t>(k)].R - poses[0].R) < 1e-12);
            std::array<ViewMaps, 2> mapsK;
            if (!same) {
                // An exact re-render of the moved hand (the live rig warps instead).
                ViewMapsRequest rk;
                rk.groundTruth = gt;
                for (int v = 0; v < 2; ++v)
                    mapsK[static_cast<size_t>(v)] = computeViewMaps(
                        scene, vps[static_cast<size_t>(v)], rays[static_cast<size_t>(v)],
                        poses[static_cast<size_t>(k)], rk);
            }
            for (int v = 0; v < 2; ++v) {
                const ViewMaps& m =
                    same ? maps0[static_cast<size_t>(v)] : mapsK[static_cast<size_t>(v)];
                ExposureRequest er;
                er.exposureS = spec.nirExposureS;
                er.gain = spec.nirGain;
                er.noiseSeed = noiseSeed(spec.seed, 1, static_cast<uint64_t>(k), kViews[v]);
                er.noise = !spec.without.noise;
                composer.compose(m, scene.sensors[static_cast<size_t>(v)], scene.projector, leds,
                                 er, image);
                png.write(names.nirPath(kViews[v], k), image);
            }
            framesJson.push_back(
                {{"index", k},
                 {"t_s", times[static_cast<size_t>(k)]},
                 {"object_to_world", transformToJson(poses[static_cast<size_t>(k)])}});
            if (gt && frames > 1) {
                char name[16];
                std::snprintf(name, sizeof name, "%04d", k);
                const auto& m = same ? maps0 : mapsK;
                const fs::path frameDir = dir / "gt" / "frames" / name;
                if (auto s = writeViewTruth(frameDir, scene, poses[static_cast<size_t>(k)],
                                            {&m[0], &m[1]}, false);
                    !s)
                    return s;
                if (scene.kind == SceneKind::Hand) {
                    // The footprint at this pose, so that what a tracker draws on a moving
                    // hand can be scored like a still frame.
                    const ViewMaps moved =
                        same ? ViewMaps{}
                             : computeViewMaps(scene, pv, projRays, poses[static_cast<size_t>(k)],
                                               preq);
                    const cv::Mat& foot = same ? projMaps.veinMask : moved.veinMask;
                    if (auto s = io::writePngAtomically(frameDir / "projector_vein_mask.png", foot);
                        !s)
                        return s;
                }
            }
        }
    }

    json grayJson;
    if (spec.writeGray) {
        const GrayCodeLayout layout(spec.projectorSize, spec.pixelsPerCode);
        if (auto s = writer.writePatterns(layout); !s)
            return s;
        double exposure = spec.scanExposureS;
        const double gain = spec.scanGain;
        if (spec.kind == CaptureKind::Plane) {
            const double bright = percentile(maps0[0].projGain, 0.98);
            if (bright > 0)
                exposure = kTargetDn / (bright * scene.sensors[0].dnPerUnit * gain);
        }
        grayJson = {{"exposure_s", exposure}, {"gain", gain}};
        io::Capture names;
        names.root = dir;
        cv::Mat pattern;
        for (int i = 0; i < layout.patternCount(); ++i) {
            const auto id = layout.patternAt(i);
            layout.render(id, pattern);
            Illumination light;
            light.nirLedFraction = 0; // the LEDs are off while scanning
            light.projectorCount = 1;
            light.projector[0] = {&pattern, 1.0};
            for (int v = 0; v < 2; ++v) {
                ExposureRequest er;
                er.exposureS = exposure;
                er.gain = gain;
                er.noiseSeed = noiseSeed(spec.seed, 2, static_cast<uint64_t>(i), kViews[v]);
                composer.compose(maps0[static_cast<size_t>(v)],
                                 scene.sensors[static_cast<size_t>(v)], scene.projector, light, er,
                                 image);
                png.write(names.grayPath(kViews[v], id), image);
            }
        }
    }
    if (auto s = png.finish(); !s)
        return s;

    if (gt) {
        const fs::path g = dir / "gt";
        if (auto s = writeViewTruth(g, scene, poses[0], {&maps0[0], &maps0[1]}, true); !s)
            return s;
        json j = sceneJson(spec, scene);
        j["nir"] = {{"exposure_s", spec.nirExposureS},
                    {"gain", spec.nirGain},
                    {"frames", spec.writeNir ? frames : 0},
                    {"fps", spec.fps},
                    {"motion", spec.motion},
                    {"motion_amplitude_mm", spec.motionAmplitudeMm}};
        if (spec.writeGray)
            j["gray"] = grayJson;
        if (framesJson.empty())
            framesJson.push_back(
                {{"index", 0}, {"t_s", 0.0}, {"object_to_world", transformToJson(poses[0])}});
        j["frames"] = framesJson;
        if (auto s = writeText(g / "scene.json", j.dump(1) + "\n"); !s)
            return s;
        if (auto s = io::writeRig(g / "calib.yaml", scene.rig()); !s)
            return s;
        if (scene.kind == SceneKind::Hand) {
            if (auto s = io::writePngAtomically(g / "projector_vein_mask.png", projMaps.veinMask);
                !s)
                return s;
        }
        if (auto s = io::writePngAtomically(g / "projector_hand_mask.png", projMaps.handMask); !s)
            return s;
        std::vector<cv::Vec3f> pts, normals;
        surfacePoints(scene, poses[0], 0.5, pts, normals);
        if (auto s = writeText(g / "skin.ply", formatPly(pts, normals)); !s)
            return s;
    }
    return {};
}

Status renderCalib(const CaptureSpec& spec, const fs::path& dir) {
    SceneOptions so;
    so.cameraSize = spec.cameraSize;
    so.projectorSize = spec.projectorSize;
    const Scene scene = makeBoardScene(spec.seed, so);
    SimRandom rng(deriveSeed(spec.seed, static_cast<uint64_t>(SeedStream::Board) + 100));
    const std::vector<BoardPose> poses = generateBoardPoses(scene, spec.poses, rng);
    if (static_cast<int>(poses.size()) < spec.poses)
        return Error::failed("simulate: could not place " + std::to_string(spec.poses) +
                             " board poses inside both cameras and the projector");
    io::CalibFile calib;
    calib.leftSize = spec.cameraSize;
    calib.rightSize = spec.cameraSize;
    calib.projSize = spec.projectorSize;
    if (spec.calibIncludeCameras) {
        calib.left = scene.rig().left;
        calib.right = scene.rig().right;
        calib.leftToRight = scene.rig().leftToRight;
    }
    if (auto s = io::CaptureWriter(dir).writeCalib(calib); !s)
        return s;
    {
        cv::FileStorage fsw(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY |
                                         cv::FileStorage::FORMAT_YAML);
        fsw << "cols" << scene.board.cols << "rows" << scene.board.rows << "square_mm"
            << scene.board.squareMm;
        if (auto s = writeText(dir / "board.yaml", fsw.releaseAndGetString()); !s)
            return s;
    }
    std::array<Viewpoint, 2> vps{cameraViewpoint(scene, View::Left),
                                 cameraViewpoint(scene, View::Right)};
    const std::array<ViewRays, 2> rays{ViewRays(vps[0].model), ViewRays(vps[1].model)};
    const GrayCodeLayout layout(spec.projectorSize, spec.pixelsPerCode);
    FrameComposer composer(spec.cameraSize, spec.projectorSize);
    PngWriter png;
    cv::Mat image, pattern;
    json posesJson = json::array();
    for (size_t p = 0; p < poses.size(); ++p) {
        char name[32];
        std::snprintf(name, sizeof name, "pose_%02d", static_cast<int>(p));
        const fs::path poseDir = dir / name;
        io::CaptureWriter poseWriter(poseDir);
        if (auto s = poseWriter.writePatterns(layout); !s)
            return s;
        io::Capture names;
        names.root = poseDir;
        ViewMapsRequest req; // a plane casts no projector shadow on itself
        for (int v = 0; v < 2; ++v) {
            const ViewMaps m =
                computeViewMaps(scene, vps[static_cast<size_t>(v)], rays[static_cast<size_t>(v)],
                                poses[p].boardToWorld, req);
            const SensorParams& sensor = scene.sensors[static_cast<size_t>(v)];
            // Under white light: the lab lights on (8x the room light) and the LEDs.
            constexpr double kLabLight = 8.0;
            cv::Mat lit = m.nir + kLabLight * m.ambient;
            ExposureRequest er;
            er.gain = 1.0;
            er.ambientScale = kLabLight;
            er.exposureS = kTargetDn / (percentile(lit, 0.98) * sensor.dnPerUnit * er.gain);
            er.noiseSeed = noiseSeed(spec.seed, 3, p, kViews[v]);
            composer.compose(m, sensor, scene.projector, Illumination{}, er, image);
            png.write(poseDir / (std::string(io::viewName(kViews[v])) + ".png"), image);
            const double grayExposure =
                kTargetDn / (percentile(m.projGain, 0.98) * sensor.dnPerUnit * 1.0);
            for (int i = 0; i < layout.patternCount(); ++i) {
                const auto id = layout.patternAt(i);
                layout.render(id, pattern);
                Illumination light;
                light.nirLedFraction = 0;
                light.projectorCount = 1;
                light.projector[0] = {&pattern, 1.0};
                ExposureRequest eg;
                eg.exposureS = grayExposure;
                eg.gain = 1.0;
                eg.noiseSeed =
                    noiseSeed(spec.seed, 4, p * 1000 + static_cast<uint64_t>(i), kViews[v]);
                composer.compose(m, sensor, scene.projector, light, eg, image);
                png.write(names.grayPath(kViews[v], id), image);
            }
        }
        auto corners = [](const std::vector<cv::Point2d>& c) {
            json a = json::array();
            for (const cv::Point2d& p2 : c)
                a.push_back({p2.x, p2.y});
            return a;
        };
        posesJson.push_back({{"index", p},
                             {"folder", name},
                             {"board_to_world", transformToJson(poses[p].boardToWorld)},
                             {"left_corners", corners(poses[p].left)},
                             {"right_corners", corners(poses[p].right)},
                             {"projector_corners", corners(poses[p].projector)}});
    }
    if (auto s = png.finish(); !s)
        return s;
    if (spec.writeGroundTruth) {
        const fs::path g = dir / "gt";
        if (auto s = makeDir(g); !s)
            return s;
        json j = sceneJson(spec, scene);
        j["board"] = {{"cols", scene.board.cols},
                      {"rows", scene.board.rows},
                      {"square_mm", scene.board.squareMm}};
        j["poses"] = posesJson;
        if (auto s = writeText(g / "scene.json", j.dump(1) + "\n"); !s)
            return s;
        if (auto s = io::writeRig(g / "calib.yaml", scene.rig()); !s)
            return s;
    }
    return {};
}

} // namespace

const char* captureKindName(CaptureKind kind) {
    switch (kind) {
    case CaptureKind::Hand:
        return "hand";
    case CaptureKind::Plane:
        return "plane";
    case CaptureKind::Calib:
        return "calib";
    }
    return "?";
}

Expected<CaptureKind> parseCaptureKind(std::string_view name) {
    if (name == "hand")
        return CaptureKind::Hand;
    if (name == "plane")
        return CaptureKind::Plane;
    if (name == "calib")
        return CaptureKind::Calib;
    return Error::badInput("--kind '" + std::string(name) + "' is not one of hand, plane, calib");
}

Status validateCaptureSpec(const CaptureSpec& s) {
    if (s.frames < 1 || s.frames > 10000)
        return Error::badInput("--frames " + std::to_string(s.frames) +
                               " is out of range 1 .. 10000");
    if (!(s.fps > 0) || s.fps > 1000)
        return Error::badInput("fps must be in (0, 1000]");
    if (!(s.tiltDeg >= 0 && s.tiltDeg <= 70))
        return Error::badInput("--tilt " + std::to_string(s.tiltDeg) +
                               " is out of range 0 .. 70 degrees");
    if (s.poses < 3 || s.poses > 50)
        return Error::badInput("--poses " + std::to_string(s.poses) + " is out of range 3 .. 50");
    if (s.pixelsPerCode < 1 || s.pixelsPerCode > 64)
        return Error::badInput("--pixels-per-code " + std::to_string(s.pixelsPerCode) +
                               " is out of range 1 .. 64");
    if (s.cameraSize.width < 64 || s.cameraSize.height < 64 || s.cameraSize.width > 8192 ||
        s.cameraSize.height > 8192)
        return Error::badInput("camera size must be 64 .. 8192 pixels a side");
    if (s.projectorSize.width < 64 || s.projectorSize.height < 64 || s.projectorSize.width > 8192 ||
        s.projectorSize.height > 8192)
        return Error::badInput("projector size must be 64 .. 8192 pixels a side");
    if (!(s.nirExposureS > 0 && s.nirExposureS <= 0.2) ||
        !(s.scanExposureS > 0 && s.scanExposureS <= 0.2))
        return Error::badInput("exposures must be in (0, 0.2] s");
    if (!(s.nirGain >= 1 && s.nirGain <= 64) || !(s.scanGain >= 1 && s.scanGain <= 64))
        return Error::badInput("gains must be in [1, 64]");
    if (s.kind != CaptureKind::Hand && s.without.any())
        return Error::badInput("--without " + sceneAblationNames(s.without) +
                               ": only a hand has parts to leave out");
    if (s.kind != CaptureKind::Hand && s.handTurnDeg != 0)
        return Error::badInput("--hand-turn: only a hand is turned");
    if (!(std::abs(s.handTurnDeg) <= 360))
        return Error::badInput("--hand-turn must be within -360 .. 360 degrees");
    if (s.kind != CaptureKind::Calib && !s.writeNir && !s.writeGray)
        return Error::badInput("a capture needs nir/ or gray/ (or both)");
    MotionOptions mo;
    mo.script = s.motion;
    mo.amplitudeMm = s.motionAmplitudeMm;
    if (auto m = MotionScript::make(mo); !m)
        return m.error().in("--motion");
    return {};
}

Status renderCapture(const CaptureSpec& spec, const fs::path& out) {
    if (auto s = validateCaptureSpec(spec); !s)
        return s;
    std::error_code ec;
    if (fs::exists(out, ec)) {
        if (!fs::is_directory(out, ec) || !fs::is_empty(out, ec))
            return Error::badInput(out.string() + ": exists and is not an empty directory");
    }
    const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
    if (auto s = makeDir(parent); !s)
        return s;
    const fs::path staging =
        parent / ("." + out.filename().string() + ".partial-" + std::to_string(::getpid()));
    fs::remove_all(staging, ec);
    if (auto s = makeDir(staging); !s)
        return s;
    Status result;
    try {
        result = spec.kind == CaptureKind::Calib ? renderCalib(spec, staging)
                                                 : renderHandOrPlane(spec, staging);
    } catch (const cv::Exception& e) {
        result = Error::failed(std::string("simulate: OpenCV: ") + e.what());
    } catch (const std::exception& e) {
        result = Error::failed(std::string("simulate: ") + e.what());
    }
    if (!result) {
        fs::remove_all(staging, ec);
        return result;
    }
    if (fs::exists(out, ec))
        fs::remove(out, ec); // the empty directory it replaces
    fs::rename(staging, out, ec);
    if (ec) {
        fs::remove_all(staging, ec);
        return Error::failed(out.string() +
                             ": cannot move the rendered capture into place: " + ec.message());
    }
    return {};
}

} // namespace vl::sim
