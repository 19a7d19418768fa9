// sim_figure.cpp - the README's picture of the simulator (docs/images/sim_nir_pair.png): a
// rendered NIR pair (top) and the same pair with its ground truth (bottom): visible veins red,
// veins below the visibility floor blue, true centrelines yellow, the hand outline green.
//   ./tests/sim/sim_figure CAPTURE_DIR OUT.png [SEED]   (renders CAPTURE_DIR if it is absent)
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hal/sim/capture_renderer.h"

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: sim_figure CAPTURE_DIR OUT.png [SEED]\n");
        return 2;
    }
    const std::string dir = argv[1], out = argv[2];
    if (!std::filesystem::exists(dir)) {
        vl::sim::CaptureSpec spec;
        spec.seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
        if (auto s = vl::sim::renderCapture(spec, dir); !s) {
            std::fprintf(stderr, "%s\n", s.error().message.c_str());
            return 1;
        }
    }
    constexpr double kScale = 0.3; // keeps the PNG small
    std::vector<cv::Mat> top, bottom;
    for (const char* v : {"left", "right"}) {
        const cv::Mat nir = cv::imread(dir + "/nir/" + v + "_0000.png", cv::IMREAD_GRAYSCALE);
        const cv::Mat veins = cv::imread(dir + "/gt/" + v + "_vein_mask.png", cv::IMREAD_GRAYSCALE);
        const cv::Mat tube =
            cv::imread(dir + "/gt/" + v + "_vein_tube_mask.png", cv::IMREAD_GRAYSCALE);
        const cv::Mat line = cv::imread(dir + "/gt/" + v + "_centreline.png", cv::IMREAD_GRAYSCALE);
        const cv::Mat hand = cv::imread(dir + "/gt/" + v + "_hand_mask.png", cv::IMREAD_GRAYSCALE);
        if (nir.empty() || veins.empty() || tube.empty() || line.empty() || hand.empty()) {
            std::fprintf(stderr, "%s: not a simulated hand capture\n", dir.c_str());
            return 1;
        }
        cv::Mat small, colour, thick, smallColour;
        cv::resize(nir, small, {}, kScale, kScale, cv::INTER_AREA);
        cv::cvtColor(small, small, cv::COLOR_GRAY2BGR);
        top.push_back(small);
        cv::cvtColor(nir, colour, cv::COLOR_GRAY2BGR);
        colour.setTo(cv::Scalar(160, 90, 40), tube & ~veins);
        colour.setTo(cv::Scalar(40, 40, 220), veins);
        cv::dilate(line, thick, cv::Mat());
        colour.setTo(cv::Scalar(0, 230, 255), thick);
        std::vector<std::vector<cv::Point>> outline;
        cv::findContours(hand, outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
        cv::drawContours(colour, outline, -1, cv::Scalar(60, 200, 60), 4);
        cv::resize(colour, smallColour, {}, kScale, kScale, cv::INTER_AREA);
        bottom.push_back(smallColour);
    }
    cv::Mat t, b, all;
    cv::hconcat(top, t);
    cv::hconcat(bottom, b);
    cv::vconcat(t, b, all);
    if (!cv::imwrite(out, all, {cv::IMWRITE_PNG_COMPRESSION, 9})) {
        std::fprintf(stderr, "%s: cannot write\n", out.c_str());
        return 1;
    }
    std::printf("wrote %s (%dx%d)\n", out.c_str(), all.cols, all.rows);
    return 0;
}
