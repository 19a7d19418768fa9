// DRIVE (real fundus photographs, manual labels): the test images 01-20 segmented with
// config/drive.toml (chosen on the training images 21-40 only), scored inside the FOV
// against the first observer. The issue asks for a mean accuracy of at least 0.937
// (Bankhead's IUWT). Accuracy, sensitivity, specificity and the AUC of the soft map are
// printed, with the second observer's scores for reference.
#include <cstdio>

#include <gtest/gtest.h>

#include "daemon/config/config_loader.h"
#include "pipeline/segmentation/segmenter.h"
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

} // namespace
} // namespace vl::segmentation
