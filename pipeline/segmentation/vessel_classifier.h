// vessel_classifier.h - supervised vessel classification on top of the IAS segmentation, for
// images that come with labelled examples (retinal photographs: DRIVE's training images).
//
// The IAS result (segmenter.h) and classic line filters give every pixel a feature vector
// (pixel_features.h); a small MLP (mlp.h) trained on labelled images turns it into the
// probability of a vessel, and the mask is that probability above the threshold chosen on
// the training images. The IAS centreline graph is kept as it is. The device's NIR path does
// not use it (there are no labelled hands); `veinlight segment` does when the config names a
// model (`segmentation.classifier_model`, config/drive.toml).
#pragma once

#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/segmentation/mlp.h"

namespace vl::segmentation {

struct VesselClassifierModel {
    std::vector<std::string> featureNames; // PixelFeatures::names() when it was trained
    Mlp net;
    float threshold = 0.5F; // probability above which a pixel is vessel
    std::string trainedOn;  // where it came from, for the reader of the model file
};

class VesselClassifier {
public:
    // BadInput when the model was trained on other features than PixelFeatures::names() (a
    // model file older or newer than the code), or its threshold is not inside (0, 1).
    static Expected<VesselClassifier> create(VesselClassifierModel model);

    [[nodiscard]] const VesselClassifierModel& model() const { return model_; }

    // The whole step for one image: its features from the image and its IAS segmentation
    // (PixelFeatures::compute's arguments), then classify().
    Status run(const cv::Mat& image, const cv::Mat1b& fov, const cv::Mat1f& iasSoft,
               const cv::Mat1b& iasMask, bool darkVessels, cv::Mat1f& probability,
               cv::Mat1b& mask) const;

    // maps: PixelFeatures::compute()'s output for an image; fov: CV_8UC1 of its size.
    // probability: 0..1 inside the FOV, 0 outside; mask: 0/255, probability > threshold.
    Status classify(const std::vector<cv::Mat1f>& maps, const cv::Mat1b& fov,
                    cv::Mat1f& probability, cv::Mat1b& mask) const;

    // Training samples from one labelled image: `count` FOV pixels drawn at random (all of
    // them when the FOV holds fewer), appended as columns of features x n to `samples` (a
    // features-major vector) with their labels (truth non-zero = 1).
    static Status appendSamples(const std::vector<cv::Mat1f>& maps, const cv::Mat1b& fov,
                                const cv::Mat1b& truth, int count, std::mt19937& rng,
                                std::vector<float>& samples, std::vector<float>& labels);

private:
    explicit VesselClassifier(VesselClassifierModel model)
        : model_(std::move(model)) {}
    VesselClassifierModel model_;
};

} // namespace vl::segmentation
