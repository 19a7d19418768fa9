// The supervised vessel classifier's parts: the MLP learns what no line separates and is
// deterministic for a seed, the pixel features are the named, standardised maps that answer a
// vessel, the classifier refuses a model of other features, and a classifier trained on one
// synthetic image finds the vessels of another.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "pipeline/segmentation/mlp.h"
#include "pipeline/segmentation/pixel_features.h"
#include "pipeline/segmentation/segmenter.h"
#include "pipeline/segmentation/vessel_classifier.h"
#include "tests/segmentation/synthetic_images.h"

namespace vl::segmentation {
namespace {

// Points in the square [-2, 2]^2, positive inside the unit circle: no line separates them.
void circleProblem(int n, uint32_t seed, Eigen::MatrixXf& x, Eigen::VectorXf& y) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-2.0F, 2.0F);
    x.resize(2, n);
    y.resize(n);
    for (int i = 0; i < n; ++i) {
        x(0, i) = u(rng);
        x(1, i) = u(rng);
        y(i) = x.col(i).squaredNorm() < 1.0F ? 1.0F : 0.0F;
    }
}

double accuracy(const Mlp& net, const Eigen::MatrixXf& x, const Eigen::VectorXf& y) {
    const Eigen::RowVectorXf p = net.predict(x);
    int right = 0;
    for (Eigen::Index i = 0; i < y.size(); ++i)
        right += (p(i) > 0.5F) == (y(i) > 0.5F);
    return static_cast<double>(right) / static_cast<double>(y.size());
}

TEST(Mlp, LearnsAClassNoLineSeparates) {
    Eigen::MatrixXf x, testX;
    Eigen::VectorXf y, testY;
    circleProblem(4000, 1, x, y);
    circleProblem(2000, 2, testX, testY);
    MlpTraining how;
    how.hidden = {16, 16};
    how.epochs = 60;
    how.batch = 64;
    how.learningRate = 5e-3F;
    auto net = Mlp::train(x, y, how);
    ASSERT_TRUE(net.ok()) << net.error().message;
    // Every point "outside" scores 0.80 here; a line does no better.
    EXPECT_GT(accuracy(*net, testX, testY), 0.95);
    EXPECT_EQ(net->inputs(), 2);
    ASSERT_EQ(net->layers().size(), 3u);
}

TEST(Mlp, TrainingIsDeterministicForASeed) {
    Eigen::MatrixXf x;
    Eigen::VectorXf y;
    circleProblem(500, 3, x, y);
    MlpTraining how;
    how.hidden = {8};
    how.epochs = 5;
    auto a = Mlp::train(x, y, how);
    auto b = Mlp::train(x, y, how);
    how.seed = 2;
    auto c = Mlp::train(x, y, how);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok());
    EXPECT_EQ(a->predict(x), b->predict(x));
    EXPECT_NE(a->predict(x), c->predict(x));
}

TEST(Mlp, RefusesLayersThatDoNotChainAndBadTrainingInput) {
    MlpLayer first{Eigen::MatrixXf::Ones(4, 3), Eigen::VectorXf::Zero(4)};
    MlpLayer wrongInputs{Eigen::MatrixXf::Ones(1, 5), Eigen::VectorXf::Zero(1)};
    auto m = Mlp::fromLayers({first, wrongInputs});
    ASSERT_FALSE(m.ok());
    EXPECT_NE(m.error().message.find("layer 2 takes 5 inputs, the layer before gives 4"),
              std::string::npos)
        << m.error().message;
    EXPECT_FALSE(Mlp::fromLayers({first}).ok()); // four outputs, not one
    MlpLayer nan{Eigen::MatrixXf::Constant(1, 3, std::nanf("")), Eigen::VectorXf::Zero(1)};
    EXPECT_FALSE(Mlp::fromLayers({nan}).ok());
    EXPECT_FALSE(Mlp::fromLayers({}).ok());

    Eigen::MatrixXf x = Eigen::MatrixXf::Zero(2, 10);
    const Eigen::VectorXf y = Eigen::VectorXf::Zero(9);
    auto t = Mlp::train(x, y, {});
    ASSERT_FALSE(t.ok());
    EXPECT_EQ(t.error().kind, ErrorKind::BadInput);
    EXPECT_NE(t.error().message.find("10 samples, 9 labels"), std::string::npos);
    x(0, 3) = std::nanf("");
    EXPECT_FALSE(Mlp::train(x, Eigen::VectorXf::Zero(10), {}).ok());
}

struct Image {
    synthetic::Rendered scene;
    SegmentationResult ias;
    std::vector<cv::Mat1f> features;
};

Image makeImage(uint64_t seed, float angle) {
    synthetic::Scene s;
    s.size = {200, 160};
    s.seed = seed;
    s.noise = 0.015F;
    Image im;
    im.scene = synthetic::render(s, {synthetic::straight({100, 80}, angle, 300, 7, 0.25F),
                                     synthetic::straight({60, 80}, angle + 70, 300, 4, 0.15F)});
    SegmentationParams p;
    p.hand.enabled = false;
    p.downsample = 1;
    p.hessian.sigmaMinPx = 1.5;
    p.hessian.sigmaMaxPx = 4.0;
    Segmenter seg(p);
    EXPECT_TRUE(seg.run(im.scene.image, im.scene.hand, im.ias, {true, true}).ok());
    EXPECT_TRUE(PixelFeatures::compute(im.scene.image, im.scene.hand, im.ias.vesselness,
                                       im.ias.mask, true, im.features)
                    .ok());
    return im;
}

TEST(PixelFeatures, EveryNamedMapIsStandardisedAndAnswersTheVessel) {
    const Image im = makeImage(1, 20);
    ASSERT_EQ(im.features.size(), PixelFeatures::names().size());
    const cv::Mat1b vessel = im.scene.truth != 0;
    const cv::Mat1b away = im.scene.truth == 0;
    for (size_t i = 0; i < im.features.size(); ++i) {
        const auto& name = PixelFeatures::names()[i];
        cv::Scalar mean, dev;
        cv::meanStdDev(im.features[i], mean, dev, im.scene.hand);
        EXPECT_NEAR(mean[0], 0.0, 1e-3) << name;
        EXPECT_NEAR(dev[0], 1.0, 1e-3) << name;
        // Bright on the (dark) vessels after the inversion, except the finest wavelet plane,
        // which is mostly noise at this width.
        if (name != "iuwt_1") {
            EXPECT_GT(cv::mean(im.features[i], vessel)[0], cv::mean(im.features[i], away)[0])
                << name;
        }
    }
}

TEST(PixelFeatures, RefusesMapsOfAnotherSizeAndAnEmptyFov) {
    const cv::Mat1b image(50, 40, uint8_t{100});
    const cv::Mat1b fov(50, 40, uint8_t{255});
    const cv::Mat1f soft(50, 40, 0.0F);
    std::vector<cv::Mat1f> maps;
    EXPECT_FALSE(PixelFeatures::compute(image, cv::Mat1b(40, 40, uint8_t{255}), soft,
                                        cv::Mat1b(50, 40, uint8_t{0}), true, maps)
                     .ok());
    EXPECT_FALSE(
        PixelFeatures::compute(image, cv::Mat1b(50, 40, uint8_t{0}), soft, fov, true, maps).ok());
    EXPECT_TRUE(
        PixelFeatures::compute(image, fov, soft, cv::Mat1b(50, 40, uint8_t{0}), true, maps).ok());
}

TEST(VesselClassifier, RefusesAModelOfOtherFeaturesOrThreshold) {
    const auto k = static_cast<Eigen::Index>(PixelFeatures::names().size());
    auto net = Mlp::fromLayers({{Eigen::MatrixXf::Zero(1, k), Eigen::VectorXf::Zero(1)}});
    ASSERT_TRUE(net.ok());
    VesselClassifierModel m{PixelFeatures::names(), *net, 0.5F, {}};
    EXPECT_TRUE(VesselClassifier::create(m).ok());
    auto renamed = m;
    renamed.featureNames.back() = "something_else";
    auto r = VesselClassifier::create(renamed);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("train it again"), std::string::npos) << r.error().message;
    auto threshold = m;
    threshold.threshold = 1.0F;
    EXPECT_FALSE(VesselClassifier::create(threshold).ok());
    auto narrow = m;
    narrow.net = *Mlp::fromLayers({{Eigen::MatrixXf::Zero(1, 3), Eigen::VectorXf::Zero(1)}});
    EXPECT_FALSE(VesselClassifier::create(narrow).ok());
}

TEST(VesselClassifier, TrainedOnOneSyntheticImageFindsTheVesselsOfAnother) {
    const Image train = makeImage(1, 20);
    const Image test = makeImage(2, 65);
    std::mt19937 rng(1);
    std::vector<float> samples, labels;
    ASSERT_TRUE(VesselClassifier::appendSamples(train.features, train.scene.hand, train.scene.truth,
                                                20000, rng, samples, labels)
                    .ok());
    const auto k = static_cast<Eigen::Index>(PixelFeatures::names().size());
    const auto n = static_cast<Eigen::Index>(labels.size());
    ASSERT_EQ(n, 20000);
    MlpTraining how;
    how.hidden = {16};
    how.epochs = 20;
    auto net = Mlp::train(Eigen::Map<const Eigen::MatrixXf>(samples.data(), k, n),
                          Eigen::Map<const Eigen::VectorXf>(labels.data(), n), how);
    ASSERT_TRUE(net.ok());
    auto classifier = VesselClassifier::create({PixelFeatures::names(), *net, 0.5F, {}});
    ASSERT_TRUE(classifier.ok());
    cv::Mat1f probability;
    cv::Mat1b mask;
    ASSERT_TRUE(classifier->classify(test.features, test.scene.hand, probability, mask).ok());
    const double overlap = cv::countNonZero(mask & test.scene.truth);
    const double dice = 2 * overlap / (cv::countNonZero(mask) + cv::countNonZero(test.scene.truth));
    EXPECT_GT(dice, 0.8);
    cv::Mat1b iasMask = test.ias.mask;
    const double iasOverlap = cv::countNonZero(iasMask & test.scene.truth);
    const double iasDice =
        2 * iasOverlap / (cv::countNonZero(iasMask) + cv::countNonZero(test.scene.truth));
    std::printf("synthetic: classifier Dice %.3f, IAS %.3f\n", dice, iasDice);
}

} // namespace
} // namespace vl::segmentation
