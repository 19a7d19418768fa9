// vessel_classifier_train.cpp - trains the supervised vessel classifier
// (pipeline/segmentation/vessel_classifier.h) on the DRIVE training images 21-40 and writes
// the model file that config/drive.toml names:
//
//   vessel_classifier_train --config config/drive.toml --out config/drive_classifier.yml
//       [--samples N] [--hidden 32x32] [--epochs E] [--seed S]
//
// Each training image is segmented by the IAS method with the config's [segmentation]
// parameters; N random FOV pixels of each (20000) with their first-observer labels train the
// network; the threshold is the one of 0.30, 0.325, .. 0.70 with the best mean accuracy on
// the training images. The test images 01-20 are never read here (drive_test.cpp scores
// them). Deterministic for a seed on one machine: the file is reproduced by the same command.
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "daemon/config/config_loader.h"
#include "hal/io/classifier_file.h"
#include "pipeline/segmentation/pixel_features.h"
#include "pipeline/segmentation/segmenter.h"
#include "pipeline/segmentation/vessel_classifier.h"
#include "tests/segmentation/eval_data.h"
#include "tests/segmentation/segmentation_metrics.h"
#include "tests/support/test_support.h"

using namespace vl::segmentation;

namespace {

struct Options {
    std::string config;
    std::string out;
    int samples = 20000;
    MlpTraining training;
};

int usage() {
    std::fprintf(stderr, "usage: vessel_classifier_train --config FILE --out MODEL.yml "
                         "[--samples N] [--hidden 32x32] [--epochs E] [--seed S]\n");
    return 2;
}

bool parseHidden(const std::string& text, std::vector<int>& out) {
    out.clear();
    size_t start = 0;
    while (start <= text.size()) {
        const size_t x = text.find('x', start);
        const std::string part = text.substr(start, x == std::string::npos ? x : x - start);
        if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos)
            return false;
        out.push_back(std::stoi(part));
        if (x == std::string::npos)
            break;
        start = x + 1;
    }
    return !out.empty();
}

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (i + 1 >= argc)
            return usage();
        const std::string v = argv[++i];
        try {
            if (a == "--config")
                o.config = v;
            else if (a == "--out")
                o.out = v;
            else if (a == "--samples")
                o.samples = std::stoi(v);
            else if (a == "--epochs")
                o.training.epochs = std::stoi(v);
            else if (a == "--seed")
                o.training.seed = static_cast<uint32_t>(std::stoul(v));
            else if (a == "--hidden") {
                if (!parseHidden(v, o.training.hidden))
                    return usage();
            } else
                return usage();
        } catch (const std::exception&) {
            return usage();
        }
    }
    if (o.config.empty() || o.out.empty() || o.samples < 1)
        return usage();
    const auto report = vl::config::loadConfig(o.config);
    if (!report.ok()) {
        std::fprintf(stderr, "%s\n", report.errors.front().c_str());
        return 2;
    }
    const SegmentationParams& params = report.config.segmentation;
    const auto images = eval::loadDrive("training");
    if (images.empty()) {
        std::fprintf(stderr, "DRIVE not found under %s\n",
                     vl::test::sharedDataDir().string().c_str());
        return 1;
    }

    const auto t0 = std::chrono::steady_clock::now();
    Segmenter seg(params);
    std::mt19937 rng(o.training.seed);
    std::vector<std::vector<cv::Mat1f>> features(images.size());
    std::vector<float> samples, labels;
    for (size_t i = 0; i < images.size(); ++i) {
        const auto& im = images[i];
        SegmentationResult r;
        if (auto s = seg.run(im.green, im.fov, r, {true, true}); !s) {
            std::fprintf(stderr, "%s: %s\n", im.name.c_str(), s.error().message.c_str());
            return 1;
        }
        if (auto s = PixelFeatures::compute(im.green, im.fov, r.vesselness, r.mask,
                                            params.darkVessels, features[i]);
            !s) {
            std::fprintf(stderr, "%s: %s\n", im.name.c_str(), s.error().message.c_str());
            return 1;
        }
        if (auto s = VesselClassifier::appendSamples(features[i], im.fov, im.manual, o.samples, rng,
                                                     samples, labels);
            !s) {
            std::fprintf(stderr, "%s: %s\n", im.name.c_str(), s.error().message.c_str());
            return 1;
        }
    }
    const auto k = static_cast<Eigen::Index>(PixelFeatures::names().size());
    const auto n = static_cast<Eigen::Index>(labels.size());
    const Eigen::Map<const Eigen::MatrixXf> x(samples.data(), k, n);
    const Eigen::Map<const Eigen::VectorXf> y(labels.data(), n);
    std::printf("features of %zu images, %td samples: %.1f s\n", images.size(), n, since(t0));

    auto net = Mlp::train(x, y, o.training);
    if (!net) {
        std::fprintf(stderr, "%s\n", net.error().message.c_str());
        return 1;
    }
    std::printf("trained: %.1f s\n", since(t0));

    VesselClassifierModel model{PixelFeatures::names(), std::move(*net), 0.5F, {}};
    std::vector<cv::Mat1f> probability(images.size());
    cv::Mat1b mask;
    {
        auto classifier = VesselClassifier::create(model);
        if (!classifier) {
            std::fprintf(stderr, "%s\n", classifier.error().message.c_str());
            return 1;
        }
        for (size_t i = 0; i < images.size(); ++i)
            if (auto s = classifier->classify(features[i], images[i].fov, probability[i], mask);
                !s) {
                std::fprintf(stderr, "%s\n", s.error().message.c_str());
                return 1;
            }
    }
    double bestAccuracy = 0;
    for (int step = 0; step <= 16; ++step) {
        const float t = 0.30F + 0.025F * static_cast<float>(step);
        double accuracy = 0;
        for (size_t i = 0; i < images.size(); ++i)
            accuracy +=
                metrics::compare(cv::Mat1b(probability[i] > t), images[i].manual, images[i].fov)
                    .accuracy;
        accuracy /= static_cast<double>(images.size());
        if (accuracy > bestAccuracy) {
            bestAccuracy = accuracy;
            model.threshold = t;
        }
    }
    std::string hidden;
    for (int h : o.training.hidden)
        hidden += (hidden.empty() ? "" : "x") + std::to_string(h);
    char provenance[256];
    std::snprintf(provenance, sizeof provenance,
                  "DRIVE training images 21-40, %d px of each, hidden %s, %d epochs, seed %u; "
                  "training accuracy %.4f at the threshold",
                  o.samples, hidden.c_str(), o.training.epochs, o.training.seed, bestAccuracy);
    model.trainedOn = provenance;
    if (auto s = vl::io::writeClassifierModel(o.out, model); !s) {
        std::fprintf(stderr, "%s\n", s.error().message.c_str());
        return 1;
    }
    std::printf("threshold %.3f, training accuracy %.4f; wrote %s (%.1f s)\n", model.threshold,
                bestAccuracy, o.out.c_str(), since(t0));
    return 0;
}
