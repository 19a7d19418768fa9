// The classifier's model file: a written model reads back to the same predictions, a broken
// file is refused naming the file and the node, and the model config/drive.toml names fits
// the features this build computes (a change of PixelFeatures without training again fails
// here, not in a user's hands).
#include <fstream>

#include <gtest/gtest.h>

#include "daemon/config/config_loader.h"
#include "hal/io/classifier_file.h"
#include "pipeline/segmentation/pixel_features.h"
#include "tests/support/test_support.h"

namespace vl::segmentation {
namespace {

namespace fs = std::filesystem;

VesselClassifierModel smallModel() {
    const auto k = static_cast<Eigen::Index>(PixelFeatures::names().size());
    std::vector<MlpLayer> layers{{Eigen::MatrixXf::Random(4, k), Eigen::VectorXf::Random(4)},
                                 {Eigen::MatrixXf::Random(1, 4), Eigen::VectorXf::Random(1)}};
    return {PixelFeatures::names(), *Mlp::fromLayers(std::move(layers)), 0.45F, "a test"};
}

class ClassifierFile : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = test::scratchDir(std::string("classifier_file_") +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
    }
    std::string write(const std::string& name, const std::string& text) const {
        const auto path = dir_ / name;
        std::ofstream(path) << text;
        return path.string();
    }
    fs::path dir_;
};

TEST_F(ClassifierFile, ReadsBackWhatItWrote) {
    const auto model = smallModel();
    const auto path = dir_ / "model.yml";
    ASSERT_TRUE(io::writeClassifierModel(path, model).ok());
    auto read = io::readClassifierModel(path);
    ASSERT_TRUE(read.ok()) << read.error().message;
    EXPECT_EQ(read->featureNames, model.featureNames);
    EXPECT_FLOAT_EQ(read->threshold, 0.45F);
    EXPECT_EQ(read->trainedOn, "a test");
    const Eigen::MatrixXf x = Eigen::MatrixXf::Random(model.net.inputs(), 20);
    EXPECT_TRUE(read->net.predict(x).isApprox(model.net.predict(x), 1e-6F));
    EXPECT_TRUE(VesselClassifier::create(std::move(*read)).ok());
}

TEST_F(ClassifierFile, RefusesABrokenFileNamingTheFileAndTheNode) {
    const std::string text = io::formatClassifierModel(smallModel());
    const auto expectRefused = [&](const std::string& path, const std::string& part) {
        auto r = io::readClassifierModel(path);
        ASSERT_FALSE(r.ok()) << path;
        EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
        EXPECT_NE(r.error().message.find(path), std::string::npos) << r.error().message;
        EXPECT_NE(r.error().message.find(part), std::string::npos) << r.error().message;
    };
    expectRefused((dir_ / "missing.yml").string(), "file not found");
    expectRefused(write("garbage.yml", "%YAML:1.0\n---\nlayers: [ {: }\n"), "YAML");
    std::string other = text;
    other.replace(other.find("classifier 1"), 12, "classifier 9");
    expectRefused(write("format.yml", other), "'format'");
    std::string noThreshold = text;
    noThreshold.replace(noThreshold.find("threshold:"), 10, "threshold_:");
    expectRefused(write("threshold.yml", noThreshold), "'threshold'");
    std::string shape = text;
    shape.replace(shape.find("cols: 4"), 7, "cols: 5");
    expectRefused(write("shape.yml", shape), "layer 2");
}

TEST(ShippedClassifier, DriveTomlNamesAModelOfThisBuildsFeatures) {
    const auto configDir = test::sourceDir() / "config";
    const auto cfg = config::loadConfig((configDir / "drive.toml").string());
    ASSERT_TRUE(cfg.ok()) << cfg.errors.front();
    auto model = io::readClassifierModel(configDir / cfg.config.classifier.model);
    ASSERT_TRUE(model.ok()) << model.error().message;
    auto classifier = VesselClassifier::create(std::move(*model));
    EXPECT_TRUE(classifier.ok()) << classifier.error().message;
}

} // namespace
} // namespace vl::segmentation
