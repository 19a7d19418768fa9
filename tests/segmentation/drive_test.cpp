// DRIVE (real fundus photographs, manual labels): the test images 01-20 segmented with
// config/drive.toml (chosen on the training images 21-40 only), scored inside the FOV
// against the first observer. The issue asks for a mean accuracy of at least 0.937
// (Bankhead's IUWT). Accuracy, sensitivity, specificity and the AUC of the soft map are
// printed, with the second observer's scores for reference.
#include <cstdio>

#include <gtest/gtest.h>

#include "daemon/config/config_loader.h"
#include "hal/io/classifier_file.h"
#include "pipeline/segmentation/segmenter.h"
#include "pipeline/segmentation/vessel_classifier.h"
#include "tests/segmentation/eval_data.h"
#include "tests/segmentation/segmentation_metrics.h"
#include "tests/support/test_support.h"

namespace vl::segmentation {
namespace {

struct Means {
    double acc = 0, se = 0, sp = 0, auc = 0;
};

TEST(DriveAccuracy, TestImagesAgainstTheFirstObserver) {
    VL_REQUIRE_DATA(dir, "drive");
    const auto cfg = config::loadConfig((test::sourceDir() / "config" / "drive.toml").string());
    ASSERT_TRUE(cfg.ok()) << cfg.errors.front();
    const auto images = eval::loadDrive("test");
    ASSERT_EQ(images.size(), 20u);
    Segmenter seg(cfg.config.segmentation);
    Means ias, observer;
    for (const auto& im : images) {
        SegmentationResult r;
        ASSERT_TRUE(seg.run(im.green, im.fov, r, {true, true}).ok()) << im.name;
        const auto s = metrics::compare(r.mask, im.manual, im.fov);
        const double a = metrics::auc(r.vesselness, im.manual, im.fov);
        std::printf("DRIVE %s: acc %.4f se %.4f sp %.4f auc %.4f\n", im.name.c_str(), s.accuracy,
                    s.sensitivity, s.specificity, a);
        ias.acc += s.accuracy;
        ias.se += s.sensitivity;
        ias.sp += s.specificity;
        ias.auc += a;
        const auto o = metrics::compare(im.second, im.manual, im.fov);
        observer.acc += o.accuracy;
        observer.se += o.sensitivity;
        observer.sp += o.specificity;
    }
    const double n = static_cast<double>(images.size());
    std::printf("DRIVE test 01-20, IAS (config/drive.toml): acc %.4f se %.4f sp %.4f auc %.4f\n",
                ias.acc / n, ias.se / n, ias.sp / n, ias.auc / n);
    std::printf("DRIVE test 01-20, 2nd observer: acc %.4f se %.4f sp %.4f\n", observer.acc / n,
                observer.se / n, observer.sp / n);
    RecordProperty("accuracy", std::to_string(ias.acc / n));
    RecordProperty("auc", std::to_string(ias.auc / n));
    EXPECT_GE(ias.acc / n, 0.937);
    EXPECT_GT(ias.auc / n, 0.9);
    EXPECT_NEAR(observer.acc / n, 0.9473, 0.0005); // the data set is the one we think it is
}

// The supervised classifier that config/drive.toml names (trained on 21-40 only, by
// vessel_classifier_train) on the IAS result of each test image: the aim is an
// accuracy of 0.945 (the second observer scores 0.9473).
TEST(DriveAccuracy, ClassifierOnTheTestImagesAgainstTheFirstObserver) {
    VL_REQUIRE_DATA(dir, "drive");
    const auto configDir = test::sourceDir() / "config";
    const auto cfg = config::loadConfig((configDir / "drive.toml").string());
    ASSERT_TRUE(cfg.ok()) << cfg.errors.front();
    ASSERT_FALSE(cfg.config.classifier.model.empty()) << "drive.toml names no classifier";
    auto model = io::readClassifierModel(configDir / cfg.config.classifier.model);
    ASSERT_TRUE(model.ok()) << model.error().message;
    auto classifier = VesselClassifier::create(std::move(*model));
    ASSERT_TRUE(classifier.ok()) << classifier.error().message;
    const auto images = eval::loadDrive("test");
    ASSERT_EQ(images.size(), 20u);
    Segmenter seg(cfg.config.segmentation);
    Means mean;
    double iasAuc = 0;
    for (const auto& im : images) {
        SegmentationResult r;
        ASSERT_TRUE(seg.run(im.green, im.fov, r, {true, true}).ok()) << im.name;
        cv::Mat1f probability;
        cv::Mat1b mask;
        ASSERT_TRUE(classifier
                        ->run(im.green, im.fov, r.vesselness, r.mask,
                              cfg.config.segmentation.darkVessels, probability, mask)
                        .ok())
            << im.name;
        const auto s = metrics::compare(mask, im.manual, im.fov);
        const double a = metrics::auc(probability, im.manual, im.fov);
        std::printf("DRIVE %s, classifier: acc %.4f se %.4f sp %.4f auc %.4f\n", im.name.c_str(),
                    s.accuracy, s.sensitivity, s.specificity, a);
        mean.acc += s.accuracy;
        mean.se += s.sensitivity;
        mean.sp += s.specificity;
        mean.auc += a;
        iasAuc += metrics::auc(r.vesselness, im.manual, im.fov);
    }
    const double n = static_cast<double>(images.size());
    std::printf("DRIVE test 01-20, IAS + classifier (config/drive.toml): acc %.4f se %.4f sp %.4f "
                "auc %.4f (the IAS soft map's auc %.4f)\n",
                mean.acc / n, mean.se / n, mean.sp / n, mean.auc / n, iasAuc / n);
    RecordProperty("accuracy", std::to_string(mean.acc / n));
    RecordProperty("auc", std::to_string(mean.auc / n));
    EXPECT_GE(mean.acc / n, 0.945);
    EXPECT_GT(mean.auc / n, iasAuc / n);
}

} // namespace
} // namespace vl::segmentation
