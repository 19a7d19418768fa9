// mlp.h - a small multilayer perceptron for two-class pixel classification: ReLU hidden
// layers, one sigmoid output (the probability of the positive class), trained by mini-batch
// Adam on the cross-entropy with an L2 penalty on the weights.
//
// Why this and not OpenCV's ml module: its ANN_MLP trains by back-propagation or RPROP on the
// whole set (minutes for the ~400k samples of the DRIVE training images) and its
// logistic regression has no hidden layer (0.92 accuracy on DRIVE against 0.95 here). A
// forward pass is three small matrix products; Eigen does them, and training is ~150 lines
// that are deterministic for a seed.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "pipeline/base/expected.h"

namespace vl::segmentation {

struct MlpLayer {
    Eigen::MatrixXf weights; // outputs x inputs
    Eigen::VectorXf bias;    // outputs
};

struct MlpTraining {
    std::vector<int> hidden{32, 32}; // units per hidden layer
    int epochs = 40;
    int batch = 256;
    float learningRate = 1e-3F;
    float l2 = 1e-4F; // times the sum of squared weights, per sample
    uint32_t seed = 1;
};

class Mlp {
public:
    Mlp() = default;
    // BadInput when the layers do not chain (each layer's inputs = the previous one's
    // outputs), the last layer has more than one output, or a value is not finite.
    static Expected<Mlp> fromLayers(std::vector<MlpLayer> layers);

    // samples: features x n (one column per sample), labels: n values 0 / 1.
    // BadInput on empty or mismatched input or a non-finite feature.
    static Expected<Mlp> train(const Eigen::MatrixXf& samples, const Eigen::VectorXf& labels,
                               const MlpTraining& how);

    [[nodiscard]] int inputs() const;
    [[nodiscard]] const std::vector<MlpLayer>& layers() const { return layers_; }

    // The positive class's probability of each column of samples (features x n).
    [[nodiscard]] Eigen::RowVectorXf predict(const Eigen::MatrixXf& samples) const;

private:
    std::vector<MlpLayer> layers_;
};

} // namespace vl::segmentation
