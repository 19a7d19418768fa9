// calibrate_support.cpp
#include "daemon/cli/calibrate_support.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <glob.h>

#include <opencv2/imgproc.hpp>

#include "hal/io/capture_dir.h"
#include "pipeline/calibration/corner_detector.h"

namespace vl::cli::calibrate {

namespace fs = std::filesystem;

namespace {
std::string sizeText(cv::Size s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height);
}
} // namespace

Expected<calibration::Chessboard> parseBoard(const std::string& text, double squareMm) {
    const auto x = text.find('x');
    calibration::Chessboard board;
    board.squareMm = squareMm;
    const auto number = [&](std::string_view s, int& out) {
        const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
        return ec == std::errc() && ptr == s.data() + s.size();
    };
    const std::string_view t(text);
    if (x == std::string::npos || !number(t.substr(0, x), board.cols) ||
        !number(t.substr(x + 1), board.rows))
        return Error::badInput("--board: \"" + text +
                               "\" is not COLSxROWS (inner corners, e.g. 9x6)");
    if (auto s = board.validate(); !s)
        return s.error().in("--board");
    return board;
}

Expected<std::vector<fs::path>> expandGlob(std::string_view option, const std::string& pattern) {
    glob_t g{};
    const int rc = ::glob(pattern.c_str(), GLOB_ERR, nullptr, &g);
    std::vector<fs::path> files;
    if (rc == 0)
        for (size_t i = 0; i < g.gl_pathc; ++i)
            files.emplace_back(g.gl_pathv[i]);
    ::globfree(&g);
    if (rc == GLOB_NOMATCH || (rc == 0 && files.empty()))
        return Error::badInput("--" + std::string(option) + " \"" + pattern +
                               "\": no file matches");
    if (rc != 0)
        return Error::badInput("--" + std::string(option) + " \"" + pattern +
                               "\": cannot list the files");
    std::sort(files.begin(), files.end());
    return files;
}

Expected<cv::Mat> ImageSet::load(const fs::path& path) {
    auto image = io::readImage(path, /*allowColour=*/true);
    if (!image)
        return image.error();
    cv::Mat gray = *image;
    if (gray.channels() == 3)
        cv::cvtColor(gray, gray, cv::COLOR_BGR2GRAY);
    gray = io::toGray8(gray);
    if (size_.empty()) {
        size_ = gray.size();
        first_ = path;
    } else if (gray.size() != size_) {
        return Error::badInput(path.string() + ": size " + sizeText(gray.size()) + ", but " +
                               first_.string() + " (the first " + what_ + " image) is " +
                               sizeText(size_) + "; a set's images must all be one size");
    }
    return gray;
}

std::optional<calibration::BoardView> findBoard(const cv::Mat& image, const fs::path& path,
                                                const calibration::Chessboard& board) {
    auto corners = calibration::detectChessboard(image, board);
    if (!corners) {
        warn(path.string() + ": board " + std::to_string(board.cols) + "x" +
             std::to_string(board.rows) + " not found, view skipped");
        return std::nullopt;
    }
    return calibration::BoardView{path.filename().string(), std::move(corners->corners),
                                  image.size()};
}

void warn(const std::string& message) {
    std::fprintf(stderr, "veinlight calibrate: warning: %s\n", message.c_str());
}

std::string px(double value) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", value);
    return buf;
}

void printStereoReport(const calibration::StereoCalibration& cal,
                       std::span<const calibration::StereoView> views) {
    // Each camera's report is indexed by the views where that camera found the board.
    std::vector<const calibration::ViewReport*> left(views.size()), right(views.size());
    for (size_t i = 0, l = 0, r = 0; i < views.size(); ++i) {
        if (views[i].left)
            left[i] = &cal.left.views[l++];
        if (views[i].right)
            right[i] = &cal.right.views[r++];
    }
    std::printf("%-40s %9s %9s %9s\n", "view (left + right)", "left px", "right px", "pair px");
    for (size_t i = 0; i < views.size(); ++i) {
        const calibration::ViewReport& pair = cal.pairs[i];
        const auto cell = [](const calibration::ViewReport* r) {
            return r ? (r->used ? px(r->rmsPx) : px(r->rmsPx) + "*") : std::string("-");
        };
        std::printf("%-40s %9s %9s %9s%s%s\n", pair.name.c_str(), cell(left[i]).c_str(),
                    cell(right[i]).c_str(), pair.used ? px(pair.rmsPx).c_str() : "-",
                    pair.note.empty() ? "" : "  ", pair.note.c_str());
    }
}

std::string describeModel(const geometry::CameraModel& cam) {
    return std::to_string(cam.dist.size()) + " distortion coefficients (" +
           (cam.dist.size() == 8 ? "rational" : "standard") + ")";
}

void printCamera(const char* name, const geometry::CameraModel& cam, double rmsPx, int views) {
    std::printf("%s: rms %s px over %d views; fx %.3f fy %.3f cx %.3f cy %.3f; %s\n", name,
                px(rmsPx).c_str(), views, cam.fx(), cam.fy(), cam.K(0, 2), cam.K(1, 2),
                describeModel(cam).c_str());
}

Status checkOutputPath(const fs::path& out) {
    std::error_code ec;
    const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
    if (!fs::is_directory(dir, ec))
        return Error::badInput("--out " + out.string() + ": folder " + dir.string() +
                               " does not exist");
    if (fs::is_directory(out, ec))
        return Error::badInput("--out " + out.string() + ": is a folder, expected a file name");
    return {};
}

} // namespace vl::cli::calibrate
