// capture_dir.cpp - strict reading and exact writing of capture directories.
#include "hal/io/capture_dir.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hal/io/atomic_file.h"
#include "hal/io/file_bytes.h"
#include "hal/io/png_chunks.h"
#include "hal/io/yaml_file.h"

namespace vl::io {

namespace fs = std::filesystem;
using structured_light::GrayCodeLayout;
using structured_light::PatternId;

namespace {

std::string sizeText(cv::Size s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height);
}

Expected<int> readIntNode(const cv::FileStorage& fs, const std::string& file, const char* name) {
    const cv::FileNode n = fs[name];
    if (n.empty())
        return Error::badInput(file + ": missing node '" + name + "'");
    if (!n.isInt())
        return Error::badInput(file + ": node '" + name + "' must be an integer");
    return static_cast<int>(n);
}

} // namespace

Expected<GrayCodeLayout> readPatternsFile(const fs::path& path) {
    const std::string file = path.string();
    cv::FileStorage fs;
    if (auto s = openYamlMapping(path, fs); !s)
        return s.error();
    cv::Mat sizeMat;
    try {
        const cv::FileNode n = fs["proj_size"];
        if (n.isMap())
            n >> sizeMat;
        else if (n.isSeq()) {
            std::vector<int> v;
            n >> v;
            sizeMat = cv::Mat(v, true);
        }
    } catch (const cv::Exception&) {
    }
    if (sizeMat.total() != 2)
        return Error::badInput(file + ": node 'proj_size' must be 1x2 [width, height]");
    sizeMat.convertTo(sizeMat, CV_32S);
    const cv::Size proj(sizeMat.at<int>(0), sizeMat.at<int>(1));
    if (proj.width < 2 || proj.height < 2 || proj.width > 16384 || proj.height > 16384)
        return Error::badInput(file + ": proj_size " + sizeText(proj) + " is out of range");
    auto mu = readIntNode(fs, file, "pixels_per_code");
    if (!mu)
        return mu.error();
    if (*mu < 1 || *mu > proj.width || *mu > proj.height)
        return Error::badInput(file + ": pixels_per_code " + std::to_string(*mu) +
                               " must be >= 1 and fit the projector");
    GrayCodeLayout layout(proj, *mu);
    const std::pair<const char*, int> expected[] = {{"col_bits", layout.columns().bits},
                                                    {"row_bits", layout.rows().bits},
                                                    {"col_shift", layout.columns().shift},
                                                    {"row_shift", layout.rows().shift}};
    for (const auto& [name, want] : expected) {
        auto v = readIntNode(fs, file, name);
        if (!v)
            return v.error();
        if (*v != want)
            return Error::badInput(file + ": " + name + " = " + std::to_string(*v) + ", but " +
                                   sizeText(proj) + " with pixels_per_code " + std::to_string(*mu) +
                                   " gives " + std::to_string(want));
    }
    return layout;
}

std::string formatPatternsYaml(const GrayCodeLayout& layout) {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY |
                                    cv::FileStorage::FORMAT_YAML);
    fs << "proj_size"
       << (cv::Mat_<int>(1, 2) << layout.projectorSize().width, layout.projectorSize().height);
    fs << "pixels_per_code" << layout.pixelsPerCode();
    fs << "col_bits" << layout.columns().bits;
    fs << "row_bits" << layout.rows().bits;
    fs << "col_shift" << layout.columns().shift;
    fs << "row_shift" << layout.rows().shift;
    return fs.releaseAndGetString();
}

Expected<cv::Mat> readImage(const fs::path& path, bool allowColour) {
    const std::string file = path.string();
    // cv::imdecode takes an int-sized buffer; a 1280x1024 frame is about 1 MiB.
    auto read = readFileBytes(path, uintmax_t{1} << 30U);
    if (!read)
        return read.error();
    std::string& bytes = *read;
    if (bytes.empty())
        return Error::badInput(file + ": is empty (0 bytes)");
    // A PNG's chunks are checked before libpng sees them (hal/io/png_chunks.h says why).
    if (hasPngSignature(bytes))
        if (auto s = checkPngChunks(bytes); !s)
            return s.error().in(file);
    cv::Mat img;
    try {
        img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, bytes.data()),
                           cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
        return Error::badInput(file + ": cannot be decoded: " + e.err);
    }
    if (img.empty())
        return Error::badInput(file + ": not a readable image");
    if (img.depth() != CV_8U && img.depth() != CV_16U)
        return Error::badInput(file + ": unsupported pixel depth (8 or 16 bit expected)");
    if (img.channels() == 4 && allowColour)
        cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
    if (img.channels() != 1 && !(allowColour && img.channels() == 3))
        return Error::badInput(file + ": has " + std::to_string(img.channels()) +
                               " channels, expected a single-channel image");
    return img;
}

Expected<cv::Mat> readImage(const fs::path& path, cv::Size expected) {
    auto img = readImage(path);
    if (!img)
        return img;
    if (img->size() != expected)
        return Error::badInput(path.string() + ": size " + sizeText(img->size()) + ", expected " +
                               sizeText(expected));
    return img;
}

cv::Mat toGray8(const cv::Mat& image) {
    if (image.depth() == CV_8U)
        return image;
    double maxValue = 0;
    cv::minMaxLoc(image, nullptr, &maxValue);
    double range = 256;
    while (range - 1 < maxValue && range < 65536)
        range *= 2;
    cv::Mat out;
    image.convertTo(out, CV_8U, 256.0 / range);
    return out;
}

fs::path Capture::nirPath(View v, int frame) const {
    char name[32];
    std::snprintf(name, sizeof name, "%s_%04d.png", viewName(v), frame);
    return root / "nir" / name;
}

fs::path Capture::grayPath(View v, const PatternId& id) const {
    return root / "gray" / (std::string(viewName(v)) + "_" + id.stem() + ".png");
}

bool Capture::hasGrayView(View v) const {
    return std::find(grayViews.begin(), grayViews.end(), v) != grayViews.end();
}

namespace {

Status scanNir(Capture& c) {
    const fs::path dir = c.root / "nir";
    std::map<int, int> seen; // frame -> bit 1 left, 2 right
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        // left_NNNN.png or right_NNNN.png, exactly.
        std::string view;
        int frame = -1;
        for (const char* v : {"left", "right"}) {
            const std::string prefix = std::string(v) + "_";
            if (name.size() == prefix.size() + 8 && name.rfind(prefix, 0) == 0 &&
                name.compare(name.size() - 4, 4, ".png") == 0 &&
                std::all_of(name.begin() + static_cast<long>(prefix.size()), name.end() - 4,
                            [](char ch) { return ch >= '0' && ch <= '9'; })) {
                view = v;
                frame = std::stoi(name.substr(prefix.size(), 4));
            }
        }
        if (view.empty())
            return Error::badInput((dir / name).string() +
                                   ": unexpected file in nir/ (expected left_NNNN.png / "
                                   "right_NNNN.png)");
        seen[frame] |= view == "left" ? 1 : 2;
    }
    if (ec)
        return Error::badInput(dir.string() + ": cannot list: " + ec.message());
    for (const auto& [frame, mask] : seen) {
        if (mask != 3)
            return Error::badInput(c.nirPath(mask == 1 ? View::Right : View::Left, frame).string() +
                                   ": missing (the other view of frame " + std::to_string(frame) +
                                   " is present)");
        c.nirFrames.push_back(frame);
    }
    if (c.nirFrames.empty())
        return Error::badInput(dir.string() + ": no NIR frames");
    return {};
}

Status scanGray(Capture& c) {
    const fs::path dir = c.root / "gray";
    auto layout = readPatternsFile(dir / "patterns.yaml");
    if (!layout)
        return layout.error();
    if (c.calib.projSize && *c.calib.projSize != layout->projectorSize())
        return Error::badInput((dir / "patterns.yaml").string() + ": proj_size " +
                               sizeText(layout->projectorSize()) + " disagrees with calib.yaml (" +
                               sizeText(*c.calib.projSize) + ")");
    auto views = grayCodeViews(dir, *layout, false);
    if (!views)
        return views.error();
    c.grayViews = std::move(*views);
    if (c.grayViews.empty())
        return Error::badInput(dir.string() + ": no pattern images");
    c.gray = *layout;
    return {};
}

} // namespace

Expected<std::vector<View>> grayCodeViews(const fs::path& dir, const GrayCodeLayout& layout,
                                          bool leftRequired) {
    std::set<std::string> expected{"patterns.yaml"};
    for (View v : {View::Left, View::Right})
        for (int i = 0; i < layout.patternCount(); ++i)
            expected.insert(std::string(viewName(v)) + "_" + layout.patternAt(i).stem() + ".png");
    std::set<std::string> present;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        if (!expected.count(name))
            return Error::badInput((dir / name).string() +
                                   ": unexpected file in gray/ (not in the pattern set of "
                                   "patterns.yaml)");
        present.insert(name);
    }
    if (ec)
        return Error::badInput(dir.string() + ": cannot list: " + ec.message());
    std::vector<View> views;
    for (View v : {View::Left, View::Right}) {
        int have = 0;
        std::string firstMissing;
        for (int i = 0; i < layout.patternCount(); ++i) {
            const std::string name =
                std::string(viewName(v)) + "_" + layout.patternAt(i).stem() + ".png";
            if (present.count(name))
                ++have;
            else if (firstMissing.empty())
                firstMissing = name;
        }
        const bool required = leftRequired && v == View::Left;
        if (have == layout.patternCount())
            views.push_back(v);
        else if (have > 0 || required)
            return Error::badInput((dir / firstMissing).string() + ": missing (" +
                                   std::to_string(layout.patternCount() - have) + " of " +
                                   std::to_string(layout.patternCount()) + " " + viewName(v) +
                                   " pattern images are absent" +
                                   (required ? "; the left set is required" : "") + ")");
    }
    return views;
}

Expected<Capture> openCapture(const fs::path& root) {
    std::error_code ec;
    if (!fs::is_directory(root, ec))
        return Error::badInput(root.string() + ": not a directory");
    Capture c;
    c.root = root;
    auto calib = readCalibFile(root / "calib.yaml");
    if (!calib)
        return calib.error();
    c.calib = *calib;
    const bool hasNir = fs::is_directory(root / "nir", ec);
    const bool hasGray = fs::is_directory(root / "gray", ec);
    if (!hasNir && !hasGray)
        return Error::badInput(root.string() + ": holds neither nir/ nor gray/");
    if (hasNir)
        if (auto s = scanNir(c); !s)
            return s.error();
    if (hasGray)
        if (auto s = scanGray(c); !s)
            return s.error();
    return c;
}

namespace {
std::optional<cv::Size> viewSize(const CalibFile& calib, View v) {
    const auto& cam = v == View::Left ? calib.left : calib.right;
    if (cam)
        return cam->size;
    return v == View::Left ? calib.leftSize : calib.rightSize;
}
} // namespace

Expected<cv::Mat> loadNir(const Capture& capture, View view, int frame) {
    const fs::path path = capture.nirPath(view, frame);
    auto size = viewSize(capture.calib, view);
    auto img = size ? readImage(path, *size) : readImage(path);
    if (!img)
        return img;
    return toGray8(*img);
}

Expected<std::vector<cv::Mat>> loadGray(const Capture& capture, View view) {
    if (!capture.gray || !capture.hasGrayView(view))
        return Error::badInput((capture.root / "gray").string() + ": no " + viewName(view) +
                               " pattern images");
    auto size = viewSize(capture.calib, view);
    std::vector<cv::Mat> images;
    images.reserve(static_cast<size_t>(capture.gray->patternCount()));
    for (int i = 0; i < capture.gray->patternCount(); ++i) {
        const fs::path path = capture.grayPath(view, capture.gray->patternAt(i));
        auto img = size ? readImage(path, *size) : readImage(path);
        if (!img)
            return img.error();
        if (!images.empty() && img->size() != images.front().size())
            return Error::badInput(path.string() + ": size " + sizeText(img->size()) +
                                   " differs from the other pattern images (" +
                                   sizeText(images.front().size()) + ")");
        images.push_back(toGray8(*img));
    }
    return images;
}

CaptureWriter::CaptureWriter(fs::path root)
    : root_(std::move(root)) {}

Status CaptureWriter::ensureDir(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
        return Error::failed(dir.string() + ": cannot create directory: " + ec.message());
    return {};
}

Status CaptureWriter::writeCalib(const CalibFile& calib) {
    if (auto s = ensureDir(root_); !s)
        return s;
    return writeCalibFile(root_ / "calib.yaml", calib);
}

Status CaptureWriter::writeNir(View view, int frame, const cv::Mat& image) {
    if (auto s = ensureDir(root_ / "nir"); !s)
        return s;
    Capture c;
    c.root = root_;
    return writePngAtomically(c.nirPath(view, frame), image);
}

Status CaptureWriter::writePatterns(const GrayCodeLayout& layout) {
    if (auto s = ensureDir(root_ / "gray"); !s)
        return s;
    return writeFileAtomically(root_ / "gray" / "patterns.yaml", formatPatternsYaml(layout));
}

Status CaptureWriter::writeGray(View view, const PatternId& id, const cv::Mat& image) {
    if (auto s = ensureDir(root_ / "gray"); !s)
        return s;
    Capture c;
    c.root = root_;
    return writePngAtomically(c.grayPath(view, id), image);
}

} // namespace vl::io
