// Real NIR forearms (VeinCV, 90 images of 512x512 with coarse hand-drawn vein lines): the
// share of the annotated lines (their centrelines) that have segmented vein within 5 px, for
// the IAS method and for the GMF baseline, with the parameters of
// tests/segmentation/veincv.toml (these images show a forearm at about 2.5x fewer pixels per
// millimetre than the device's camera sees a hand; chosen on the 75 training images).
//
// Recall grows with the area a method marks, so the comparison is made at equal area: GMF's
// threshold is calibrated on the training images so that its mean mask area equals the IAS
// mask's there, then both are scored on the training and on the 15 validation images. The
// issue asks IAS to beat GMF. Precision (segmented centreline within 5 px of an annotation;
// the annotations mark the main veins only, so it is low for both) is printed too.
#include <cstdio>

#include <gtest/gtest.h>

#include "daemon/config/config_loader.h"
#include "pipeline/segmentation/gaussian_matched_filter.h"
#include "pipeline/segmentation/segmenter.h"
#include "tests/segmentation/eval_data.h"
#include "tests/segmentation/segmentation_metrics.h"
#include "tests/support/test_support.h"

namespace vl::segmentation {
namespace {

struct Score {
    double recall = 0, precision = 0, area = 0;
};

Score score(const std::vector<eval::NirImage>& images, const std::vector<cv::Mat1b>& masks) {
    Score s;
    for (size_t i = 0; i < images.size(); ++i) {
        s.recall += metrics::recallWithin(metrics::centerlineOf(images[i].lines), masks[i], 5.0);
        s.precision += metrics::recallWithin(metrics::centerlineOf(masks[i]), images[i].lines, 5.0);
        s.area += cv::countNonZero(masks[i]) / static_cast<double>(masks[i].total());
    }
    const double n = static_cast<double>(images.size());
    return {s.recall / n, s.precision / n, s.area / n};
}

std::vector<cv::Mat1b> runIas(const std::vector<eval::NirImage>& images,
                              const SegmentationParams& p) {
    Segmenter seg(p);
    std::vector<cv::Mat1b> out;
    for (const auto& im : images) {
        SegmentationResult r;
        seg.reset();
        EXPECT_TRUE(seg.run(im.gray, cv::Mat(), r).ok()) << im.name;
        out.push_back(r.mask.clone());
    }
    return out;
}

std::vector<cv::Mat1b> runGmf(const std::vector<eval::NirImage>& images,
                              const SegmentationParams& p) {
    GaussianMatchedFilter gmf;
    std::vector<cv::Mat1b> out;
    for (const auto& im : images) {
        GmfResult r;
        EXPECT_TRUE(gmf.run(im.gray, cv::Mat(), p, r).ok()) << im.name;
        out.push_back(r.mask.clone());
    }
    return out;
}

TEST(NirForearms, IasFindsMoreOfTheAnnotatedVeinsThanGmfAtEqualArea) {
    VL_REQUIRE_DATA(dir, "veincv_nir_forearm");
    const auto cfg =
        config::loadConfig((test::sourceDir() / "tests" / "segmentation" / "veincv.toml").string());
    ASSERT_TRUE(cfg.ok()) << cfg.errors.front();
    const auto train = eval::loadNirForearms("train");
    const auto val = eval::loadNirForearms("val");
    ASSERT_EQ(train.size() + val.size(), 90u);
    const SegmentationParams& p = cfg.config.segmentation;

    const Score iasTrain = score(train, runIas(train, p));
    // GMF's threshold for the same mean area on the training images (area falls with it).
    SegmentationParams g = p;
    double lo = -2.0, hi = 6.0;
    for (int it = 0; it < 10; ++it) {
        g.gmf.threshold = 0.5 * (lo + hi);
        const Score s = score(train, runGmf(train, g));
        (s.area > iasTrain.area ? lo : hi) = g.gmf.threshold;
    }
    g.gmf.threshold = 0.5 * (lo + hi);
    const Score gmfTrain = score(train, runGmf(train, g));
    const Score iasVal = score(val, runIas(val, p));
    const Score gmfVal = score(val, runGmf(val, g));
    for (auto [name, s] : {std::pair{"train IAS", &iasTrain},
                           {"train GMF", &gmfTrain},
                           {"val IAS", &iasVal},
                           {"val GMF", &gmfVal}})
        std::printf("NIR forearms %s: recall@5px %.3f precision@5px %.3f mask area %.4f\n", name,
                    s->recall, s->precision, s->area);
    std::printf("NIR forearms: GMF threshold %.3f (mean + t * std) for IAS's area\n",
                g.gmf.threshold);
    EXPECT_NEAR(gmfTrain.area, iasTrain.area, 0.1 * iasTrain.area);
    EXPECT_GT(iasTrain.recall, gmfTrain.recall);
    EXPECT_GT(iasVal.recall, gmfVal.recall);
}

} // namespace
} // namespace vl::segmentation
