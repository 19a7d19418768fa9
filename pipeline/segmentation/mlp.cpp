// mlp.cpp - see mlp.h.
#include "pipeline/segmentation/mlp.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

namespace vl::segmentation {
namespace {

Eigen::ArrayXXf sigmoid(const Eigen::ArrayXXf& z) {
    return 1.0F / (1.0F + (-z).exp());
}

// Adam's moment estimates for one parameter block.
struct AdamState {
    Eigen::MatrixXf m, v;
    AdamState(Eigen::Index rows, Eigen::Index cols)
        : m(Eigen::MatrixXf::Zero(rows, cols))
        , v(Eigen::MatrixXf::Zero(rows, cols)) {}

    // param: a layer's weights or its bias (a one-column block).
    void step(Eigen::Ref<Eigen::MatrixXf> param, const Eigen::MatrixXf& grad, float rate, int t) {
        constexpr float kBeta1 = 0.9F, kBeta2 = 0.999F, kEps = 1e-8F;
        m = kBeta1 * m + (1 - kBeta1) * grad;
        v = kBeta2 * v + (1 - kBeta2) * grad.cwiseAbs2();
        const float c1 = 1 - std::pow(kBeta1, static_cast<float>(t));
        const float c2 = 1 - std::pow(kBeta2, static_cast<float>(t));
        param.array() -= rate * (m.array() / c1) / ((v.array() / c2).sqrt() + kEps);
    }
};

} // namespace

Expected<Mlp> Mlp::fromLayers(std::vector<MlpLayer> layers) {
    if (layers.empty())
        return Error::badInput("MLP: no layers");
    for (size_t i = 0; i < layers.size(); ++i) {
        const auto& l = layers[i];
        const std::string which = "MLP layer " + std::to_string(i + 1);
        if (l.weights.rows() == 0 || l.weights.cols() == 0 || l.bias.size() != l.weights.rows())
            return Error::badInput(which + ": " + std::to_string(l.weights.rows()) + "x" +
                                   std::to_string(l.weights.cols()) + " weights with " +
                                   std::to_string(l.bias.size()) + " biases");
        if (i > 0 && l.weights.cols() != layers[i - 1].weights.rows())
            return Error::badInput(which + " takes " + std::to_string(l.weights.cols()) +
                                   " inputs, the layer before gives " +
                                   std::to_string(layers[i - 1].weights.rows()));
        if (!l.weights.allFinite() || !l.bias.allFinite())
            return Error::badInput(which + ": a weight or bias is not finite");
    }
    if (layers.back().weights.rows() != 1)
        return Error::badInput("MLP: the last layer must have one output, it has " +
                               std::to_string(layers.back().weights.rows()));
    Mlp m;
    m.layers_ = std::move(layers);
    return m;
}

int Mlp::inputs() const {
    return layers_.empty() ? 0 : static_cast<int>(layers_.front().weights.cols());
}

Eigen::RowVectorXf Mlp::predict(const Eigen::MatrixXf& samples) const {
    Eigen::MatrixXf a = samples;
    for (size_t i = 0; i + 1 < layers_.size(); ++i)
        a = ((layers_[i].weights * a).colwise() + layers_[i].bias).cwiseMax(0.0F);
    const auto& out = layers_.back();
    const Eigen::ArrayXXf z = (out.weights * a).colwise() + out.bias;
    return sigmoid(z).matrix();
}

Expected<Mlp> Mlp::train(const Eigen::MatrixXf& samples, const Eigen::VectorXf& labels,
                         const MlpTraining& how) {
    const Eigen::Index n = samples.cols();
    if (n == 0 || samples.rows() == 0)
        return Error::badInput("MLP training: no samples");
    if (labels.size() != n)
        return Error::badInput("MLP training: " + std::to_string(n) + " samples, " +
                               std::to_string(labels.size()) + " labels");
    if (!samples.allFinite())
        return Error::badInput("MLP training: a feature is not finite");
    if (how.epochs < 1 || how.batch < 1 || !(how.learningRate > 0) ||
        std::any_of(how.hidden.begin(), how.hidden.end(), [](int h) { return h < 1; }))
        return Error::badInput("MLP training: epochs, batch, rate and layer sizes must be > 0");

    std::mt19937 rng(how.seed);
    std::vector<MlpLayer> layers;
    int fanIn = static_cast<int>(samples.rows());
    std::vector<int> sizes = how.hidden;
    sizes.push_back(1);
    for (int fanOut : sizes) {
        // Glorot's uniform initialisation: unit-variance activations at the start.
        const float limit = std::sqrt(6.0F / static_cast<float>(fanIn + fanOut));
        std::uniform_real_distribution<float> u(-limit, limit);
        MlpLayer l{Eigen::MatrixXf(fanOut, fanIn), Eigen::VectorXf::Zero(fanOut)};
        for (Eigen::Index k = 0; k < l.weights.size(); ++k)
            l.weights.data()[k] = u(rng);
        layers.push_back(std::move(l));
        fanIn = fanOut;
    }
    std::vector<AdamState> adamW, adamB;
    for (const auto& l : layers) {
        adamW.emplace_back(l.weights.rows(), l.weights.cols());
        adamB.emplace_back(l.bias.rows(), 1);
    }

    std::vector<Eigen::Index> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    const size_t depth = layers.size();
    std::vector<Eigen::MatrixXf> act(depth + 1); // act[0] = the batch, act[i] = layer i's output
    Eigen::RowVectorXf batchY(how.batch);
    int t = 0;
    for (int epoch = 0; epoch < how.epochs; ++epoch) {
        std::shuffle(order.begin(), order.end(), rng);
        for (Eigen::Index start = 0; start < n; start += how.batch) {
            const Eigen::Index b = std::min<Eigen::Index>(how.batch, n - start);
            act[0].resize(samples.rows(), b);
            batchY.resize(b);
            for (Eigen::Index j = 0; j < b; ++j) {
                act[0].col(j) = samples.col(order[static_cast<size_t>(start + j)]);
                batchY(j) = labels(order[static_cast<size_t>(start + j)]);
            }
            for (size_t i = 0; i < depth; ++i) {
                Eigen::MatrixXf z = (layers[i].weights * act[i]).colwise() + layers[i].bias;
                act[i + 1] = i + 1 < depth ? Eigen::MatrixXf(z.cwiseMax(0.0F))
                                           : Eigen::MatrixXf(sigmoid(z.array()).matrix());
            }
            // d(cross-entropy)/dz of the sigmoid output is p - y; the mean over the batch.
            Eigen::MatrixXf delta = (act[depth] - batchY) / static_cast<float>(b);
            ++t;
            for (size_t i = depth; i-- > 0;) {
                const Eigen::MatrixXf gradW =
                    delta * act[i].transpose() + how.l2 * layers[i].weights;
                const Eigen::MatrixXf gradB = delta.rowwise().sum();
                if (i > 0) // through the ReLU of the layer below
                    delta = ((layers[i].weights.transpose() * delta).array() *
                             (act[i].array() > 0.0F).cast<float>())
                                .matrix();
                adamW[i].step(layers[i].weights, gradW, how.learningRate, t);
                adamB[i].step(layers[i].bias, gradB, how.learningRate, t);
            }
        }
    }
    return fromLayers(std::move(layers));
}

} // namespace vl::segmentation
