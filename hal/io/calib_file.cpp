// calib_file.cpp - calib.yaml through cv::FileStorage, with every node validated.
#include "hal/io/calib_file.h"

#include <cmath>

#include "hal/io/atomic_file.h"
#include "hal/io/yaml_file.h"

namespace vl::io {

namespace {

using geometry::CameraModel;
using geometry::RigidTransform;

struct Reader {
    cv::FileStorage& fs;
    std::string file;

    [[nodiscard]] bool has(const char* name) const { return !fs[name].empty(); }

    Expected<cv::Mat> matrix(const char* name) const {
        const cv::FileNode node = fs[name];
        cv::Mat m;
        try {
            if (node.isMap())
                node >> m;
            else if (node.isSeq()) {
                std::vector<double> v;
                node >> v;
                m = cv::Mat(v, true).reshape(1, 1);
            }
        } catch (const cv::Exception& e) {
            return Error::badInput(file + ": node '" + name + "' is not a matrix: " + e.what());
        }
        if (m.empty())
            return Error::badInput(file + ": node '" + name + "' is not a matrix");
        cv::Mat d;
        m.convertTo(d, CV_64F);
        for (auto it = d.begin<double>(); it != d.end<double>(); ++it)
            if (!std::isfinite(*it))
                return Error::badInput(file + ": node '" + name + "' holds a non-finite value");
        return d;
    }

    Expected<cv::Matx33d> matx33(const char* name) const {
        auto m = matrix(name);
        if (!m)
            return m.error();
        if (m->rows != 3 || m->cols != 3)
            return Error::badInput(file + ": node '" + name + "' is " + std::to_string(m->rows) +
                                   "x" + std::to_string(m->cols) + ", expected 3x3");
        return cv::Matx33d(m->ptr<double>());
    }

    Expected<cv::Vec3d> vec3(const char* name) const {
        auto m = matrix(name);
        if (!m)
            return m.error();
        if (m->total() != 3 || (m->rows != 1 && m->cols != 1))
            return Error::badInput(file + ": node '" + name + "' must be 3x1");
        return cv::Vec3d(m->ptr<double>());
    }

    Expected<cv::Size> size(const char* name) const {
        auto m = matrix(name);
        if (!m)
            return m.error();
        if (m->total() != 2 || (m->rows != 1 && m->cols != 1))
            return Error::badInput(file + ": node '" + name + "' must be 1x2 [width, height]");
        const double w = m->at<double>(0), h = m->at<double>(1);
        if (w < 1 || h < 1 || w > 65535 || h > 65535 || w != std::floor(w) || h != std::floor(h))
            return Error::badInput(file + ": node '" + name + "' is not a valid image size");
        return cv::Size(static_cast<int>(w), static_cast<int>(h));
    }

    Expected<std::vector<double>> distortion(const char* name) const {
        auto m = matrix(name);
        if (!m)
            return m.error();
        const size_t n = m->total();
        if ((m->rows != 1 && m->cols != 1) || !(n == 4 || n == 5 || n == 8 || n == 12 || n == 14))
            return Error::badInput(file + ": node '" + name + "' has " + std::to_string(n) +
                                   " coefficients, expected 1xN with N in {4,5,8,12,14}");
        return std::vector<double>(m->begin<double>(), m->end<double>());
    }

    Expected<RigidTransform> transform(const char* rName, const char* tName) const {
        auto R = matx33(rName);
        if (!R)
            return R.error();
        auto t = vec3(tName);
        if (!t)
            return t.error();
        const cv::Matx33d shouldBeI = R->t() * (*R);
        const double orthoError = cv::norm(shouldBeI - cv::Matx33d::eye(), cv::NORM_INF);
        if (orthoError > 1e-6 || cv::determinant(*R) < 0)
            return Error::badInput(file + ": node '" + rName + "' is not a rotation matrix");
        return RigidTransform{*R, *t};
    }

    // Intrinsics "<prefix>_K", "<prefix>_dist", "<prefix>_size": all or nothing.
    Expected<std::optional<CameraModel>> camera(const std::string& prefix) const {
        const std::string k = prefix + "_K", d = prefix + "_dist", s = prefix + "_size";
        const bool hasK = has(k.c_str()), hasD = has(d.c_str());
        if (!hasK && !hasD)
            return std::optional<CameraModel>{};
        if (hasK != hasD)
            return Error::badInput(file + ": '" + (hasK ? k : d) + "' without '" + (hasK ? d : k) +
                                   "'");
        if (!has(s.c_str()))
            return Error::badInput(file + ": '" + k + "' without '" + s + "'");
        CameraModel cam;
        auto K = matx33(k.c_str());
        if (!K)
            return K.error();
        auto dist = distortion(d.c_str());
        if (!dist)
            return dist.error();
        auto sz = size(s.c_str());
        if (!sz)
            return sz.error();
        cam.K = *K;
        cam.dist = *dist;
        cam.size = *sz;
        if (!(cam.K(0, 0) > 0 && cam.K(1, 1) > 0) || cam.K(1, 0) != 0 || cam.K(2, 0) != 0 ||
            cam.K(2, 1) != 0 || std::abs(cam.K(2, 2) - 1.0) > 1e-12)
            return Error::badInput(file + ": '" + k + "' is not an intrinsic matrix " +
                                   "[fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
        cam.K(2, 2) = 1.0;
        return std::optional<CameraModel>{cam};
    }
};

void writeCamera(cv::FileStorage& fs, const std::string& prefix, const CameraModel& cam) {
    fs << prefix + "_K" << cv::Mat(cam.K);
    fs << prefix + "_dist" << cv::Mat(cam.dist, true).reshape(1, 1);
}

void writeSize(cv::FileStorage& fs, const std::string& name, cv::Size s) {
    fs << name << (cv::Mat_<int>(1, 2) << s.width, s.height);
}

} // namespace

Expected<geometry::Rig> CalibFile::rig(const std::string& where) const {
    if (!left || !right)
        return Error::badInput(where + ": needs left_K/left_dist and right_K/right_dist");
    if (!leftToRight)
        return Error::badInput(where + ": needs R and T (left -> right camera)");
    geometry::Rig r;
    r.left = *left;
    r.right = *right;
    r.leftToRight = *leftToRight;
    if (projector && leftToProjector) {
        r.projector = projector;
        r.leftToProjector = leftToProjector;
    }
    return r;
}

Expected<CalibFile> readCalibFile(const std::filesystem::path& path) {
    const std::string file = path.string();
    cv::FileStorage fs;
    if (auto s = openYamlMapping(path, fs); !s)
        return s.error();
    Reader rd{fs, file};
    CalibFile c;
    for (auto [name, slot] :
         {std::pair{"left_size", &c.leftSize}, std::pair{"right_size", &c.rightSize},
          std::pair{"proj_size", &c.projSize}}) {
        if (rd.has(name)) {
            auto s = rd.size(name);
            if (!s)
                return s.error();
            *slot = *s;
        }
    }
    for (auto [prefix, slot] : {std::pair{"left", &c.left}, std::pair{"right", &c.right},
                                std::pair{"proj", &c.projector}}) {
        auto cam = rd.camera(prefix);
        if (!cam)
            return cam.error();
        *slot = *cam;
    }
    if (rd.has("R") || rd.has("T")) {
        auto t = rd.transform("R", "T");
        if (!t)
            return t.error();
        c.leftToRight = *t;
    }
    if (rd.has("proj_R") || rd.has("proj_T")) {
        auto t = rd.transform("proj_R", "proj_T");
        if (!t)
            return t.error();
        c.leftToProjector = *t;
    }
    if (c.projector.has_value() != c.leftToProjector.has_value())
        return Error::badInput(file + ": projector nodes incomplete: proj_K/proj_dist and " +
                               "proj_R/proj_T must come together");
    return c;
}

Expected<geometry::Rig> readRig(const std::filesystem::path& path) {
    auto c = readCalibFile(path);
    if (!c)
        return c.error();
    return c->rig(path.string());
}

std::string formatCalibYaml(const CalibFile& c) {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY |
                                    cv::FileStorage::FORMAT_YAML);
    const auto sizeOf = [](const std::optional<cv::Size>& s,
                           const std::optional<CameraModel>& cam) -> std::optional<cv::Size> {
        return cam ? std::optional<cv::Size>(cam->size) : s;
    };
    if (auto s = sizeOf(c.leftSize, c.left))
        writeSize(fs, "left_size", *s);
    if (auto s = sizeOf(c.rightSize, c.right))
        writeSize(fs, "right_size", *s);
    if (auto s = sizeOf(c.projSize, c.projector))
        writeSize(fs, "proj_size", *s);
    if (c.left)
        writeCamera(fs, "left", *c.left);
    if (c.right)
        writeCamera(fs, "right", *c.right);
    if (c.leftToRight) {
        fs << "R" << cv::Mat(c.leftToRight->R);
        fs << "T" << cv::Mat(c.leftToRight->t);
    }
    if (c.projector)
        writeCamera(fs, "proj", *c.projector);
    if (c.leftToProjector) {
        fs << "proj_R" << cv::Mat(c.leftToProjector->R);
        fs << "proj_T" << cv::Mat(c.leftToProjector->t);
    }
    return fs.releaseAndGetString();
}

std::string formatCalibYaml(const geometry::Rig& rig) {
    CalibFile c;
    c.left = rig.left;
    c.right = rig.right;
    c.leftToRight = rig.leftToRight;
    if (rig.hasProjector()) {
        c.projector = rig.projector;
        c.leftToProjector = rig.leftToProjector;
    }
    return formatCalibYaml(c);
}

Status writeRig(const std::filesystem::path& path, const geometry::Rig& rig) {
    return writeFileAtomically(path, formatCalibYaml(rig));
}

Status writeCalibFile(const std::filesystem::path& path, const CalibFile& calib) {
    return writeFileAtomically(path, formatCalibYaml(calib));
}

} // namespace vl::io
