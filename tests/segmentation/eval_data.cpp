// eval_data.cpp - see eval_data.h.
#include "tests/segmentation/eval_data.h"

#include <algorithm>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/test_support.h"

namespace fs = std::filesystem;

namespace vl::segmentation::eval {

std::vector<DriveImage> loadDrive(const std::string& split) {
    std::vector<DriveImage> out;
    const fs::path root = test::dataSet("drive");
    if (root.empty())
        return out;
    const bool test = split == "test";
    const int first = test ? 1 : 21, last = test ? 20 : 40;
    for (int i = first; i <= last; ++i) {
        char id[16]; // room for any int: -Wformat-truncation at -O0 (the sanitizer builds)
        std::snprintf(id, sizeof id, "%02d", i);
        const fs::path dir = root / split;
        const std::string tag = test ? "test" : "training";
        DriveImage d;
        d.name = id;
        const cv::Mat bgr =
            cv::imread((dir / "images" / (d.name + "_" + tag + ".png")).string(), cv::IMREAD_COLOR);
        if (bgr.empty())
            continue;
        cv::extractChannel(bgr, d.green, 1);
        d.fov = cv::imread((dir / "mask" / (d.name + "_" + tag + "_mask.png")).string(),
                           cv::IMREAD_GRAYSCALE);
        d.manual = cv::imread((dir / "1st_manual" / (d.name + "_manual1.png")).string(),
                              cv::IMREAD_GRAYSCALE);
        if (test)
            d.second = cv::imread((dir / "2nd_manual" / (d.name + "_manual2.png")).string(),
                                  cv::IMREAD_GRAYSCALE);
        d.fov = d.fov > 127;
        d.manual = d.manual > 127;
        if (!d.second.empty())
            d.second = d.second > 127;
        out.push_back(std::move(d));
    }
    return out;
}

cv::Mat1b nirToGray(const cv::Mat& bgr) {
    if (bgr.channels() == 1)
        return bgr;
    cv::Mat1b g;
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    return g;
}

std::vector<NirImage> loadNirForearms(const std::string& split) {
    std::vector<NirImage> out;
    const fs::path root = test::dataSet("veincv_nir_forearm");
    if (root.empty())
        return out;
    std::vector<std::string> splits;
    if (split == "all")
        splits = {"train", "val"};
    else
        splits = {split};
    for (const std::string& s : splits) {
        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(root / "img" / s))
            files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const fs::path& f : files) {
            std::string stem = f.stem().string();
            if (stem.rfind("Image_", 0) != 0)
                continue;
            const fs::path maskPath = root / "mask" / s / ("mask_" + stem.substr(6) + ".png");
            NirImage n;
            n.name = stem;
            const cv::Mat bgr = cv::imread(f.string(), cv::IMREAD_COLOR);
            const cv::Mat lines = cv::imread(maskPath.string(), cv::IMREAD_GRAYSCALE);
            if (bgr.empty() || lines.empty())
                continue;
            n.gray = nirToGray(bgr);
            n.lines = lines > 127;
            out.push_back(std::move(n));
        }
    }
    return out;
}

std::vector<SimView> loadSimCapture(const std::string& dir) {
    std::vector<SimView> out;
    const fs::path root(dir);
    for (const char* view : {"left", "right"}) {
        SimView v;
        v.name = root.filename().string() + "/" + view;
        const std::string vw(view);
        v.nir = cv::imread((root / "nir" / (vw + "_0000.png")).string(), cv::IMREAD_GRAYSCALE);
        v.hand = cv::imread((root / "gt" / (vw + "_hand_mask.png")).string(), cv::IMREAD_GRAYSCALE);
        v.veins =
            cv::imread((root / "gt" / (vw + "_vein_mask.png")).string(), cv::IMREAD_GRAYSCALE);
        v.centreline =
            cv::imread((root / "gt" / (vw + "_centreline.png")).string(), cv::IMREAD_GRAYSCALE);
        if (v.nir.empty() || v.hand.empty() || v.veins.empty() || v.centreline.empty())
            return {};
        out.push_back(std::move(v));
    }
    return out;
}

} // namespace vl::segmentation::eval
