// vessel_classifier.cpp - see vessel_classifier.h.
#include "pipeline/segmentation/vessel_classifier.h"

#include <algorithm>

#include "pipeline/segmentation/pixel_features.h"

namespace vl::segmentation {
namespace {

// Pixels classified per forward pass: large enough for Eigen's matrix products to pay, small
// enough that the activations stay in the cache.
constexpr int kChunk = 4096;

Status checkMaps(const std::vector<cv::Mat1f>& maps, const cv::Mat1b& fov, size_t expected) {
    if (maps.size() != expected)
        return Error::badInput("vessel classifier: " + std::to_string(maps.size()) +
                               " feature maps, the model takes " + std::to_string(expected));
    for (const auto& m : maps)
        if (m.size() != fov.size())
            return Error::badInput("vessel classifier: a feature map is not the FOV's size");
    return {};
}

} // namespace

Expected<VesselClassifier> VesselClassifier::create(VesselClassifierModel model) {
    const auto& expected = PixelFeatures::names();
    if (model.featureNames != expected) {
        std::string got;
        for (const auto& n : model.featureNames)
            got += (got.empty() ? "" : ", ") + n;
        return Error::badInput("the classifier was trained on other features (" +
                               std::to_string(model.featureNames.size()) + ": " + got +
                               ") than this build computes (" + std::to_string(expected.size()) +
                               "); train it again");
    }
    if (model.net.inputs() != static_cast<int>(expected.size()))
        return Error::badInput("the classifier's network takes " +
                               std::to_string(model.net.inputs()) + " inputs, it names " +
                               std::to_string(expected.size()) + " features");
    if (!(model.threshold > 0.0F && model.threshold < 1.0F))
        return Error::badInput("the classifier's threshold " + std::to_string(model.threshold) +
                               " is not inside (0, 1)");
    return VesselClassifier(std::move(model));
}

Status VesselClassifier::run(const cv::Mat& image, const cv::Mat1b& fov, const cv::Mat1f& iasSoft,
                             const cv::Mat1b& iasMask, bool darkVessels, cv::Mat1f& probability,
                             cv::Mat1b& mask) const {
    std::vector<cv::Mat1f> maps;
    if (auto s = PixelFeatures::compute(image, fov, iasSoft, iasMask, darkVessels, maps); !s)
        return s;
    return classify(maps, fov, probability, mask);
}

Status VesselClassifier::classify(const std::vector<cv::Mat1f>& maps, const cv::Mat1b& fov,
                                  cv::Mat1f& probability, cv::Mat1b& mask) const {
    if (auto s = checkMaps(maps, fov, model_.featureNames.size()); !s)
        return s;
    probability.create(fov.size());
    probability.setTo(0.0F);
    mask.create(fov.size());
    mask.setTo(0);
    std::vector<cv::Point> where;
    cv::findNonZero(fov, where);
    const auto k = static_cast<Eigen::Index>(maps.size());
    Eigen::MatrixXf chunk(k, kChunk);
    for (size_t start = 0; start < where.size(); start += kChunk) {
        const size_t n = std::min<size_t>(kChunk, where.size() - start);
        chunk.resize(k, static_cast<Eigen::Index>(n));
        for (size_t j = 0; j < n; ++j) {
            const cv::Point p = where[start + j];
            for (Eigen::Index f = 0; f < k; ++f)
                chunk(f, static_cast<Eigen::Index>(j)) = maps[static_cast<size_t>(f)](p);
        }
        const Eigen::RowVectorXf prob = model_.net.predict(chunk);
        for (size_t j = 0; j < n; ++j) {
            const cv::Point p = where[start + j];
            const float v = prob(static_cast<Eigen::Index>(j));
            probability(p) = v;
            mask(p) = v > model_.threshold ? 255 : 0;
        }
    }
    return {};
}

Status VesselClassifier::appendSamples(const std::vector<cv::Mat1f>& maps, const cv::Mat1b& fov,
                                       const cv::Mat1b& truth, int count, std::mt19937& rng,
                                       std::vector<float>& samples, std::vector<float>& labels) {
    if (auto s = checkMaps(maps, fov, PixelFeatures::names().size()); !s)
        return s;
    if (truth.size() != fov.size())
        return Error::badInput("vessel classifier: the labels are not the FOV's size");
    std::vector<cv::Point> where;
    cv::findNonZero(fov, where);
    std::shuffle(where.begin(), where.end(), rng);
    where.resize(std::min(where.size(), static_cast<size_t>(std::max(count, 0))));
    for (const cv::Point p : where) {
        for (const auto& m : maps)
            samples.push_back(m(p));
        labels.push_back(truth(p) != 0 ? 1.0F : 0.0F);
    }
    return {};
}

} // namespace vl::segmentation
