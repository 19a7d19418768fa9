// Real captures (../shared/data/procam_graycode_kamino410): our decoder against OpenCV's
// GrayCodePattern on the same images. Printed figures go into the report.
#include <cstdio>

#include <gtest/gtest.h>

#include "pipeline/structured_light/gray_code_decoder.h"
#include "tests/structured_light/kamino410.h"
#include "tests/support/test_support.h"

namespace vl::structured_light {
namespace {

TEST(Kamino410, DecodesMoreLitPixelsThanOpenCvAndAgreesWithIt) {
    VL_REQUIRE_DATA(dir, "procam_graycode_kamino410");
    for (int c = 0; c < test::kKaminoCaptures; ++c) {
        auto capture = test::loadKaminoCapture(dir, c);
        ASSERT_TRUE(capture.ok()) << capture.error().message;
        const cv::Mat lit = test::kaminoLitMask(*capture);
        const int litCount = cv::countNonZero(lit);

        GrayCodeDecoder decoder(capture->scheme.columns, capture->scheme.rows, DecoderParams{});
        DecodedView ours;
        ASSERT_TRUE(decoder.decode(capture->layoutOrder, ours).ok());
        auto pattern = test::kaminoOpenCvPattern();
        test::OpenCvDecoded cvd;
        test::decodeWithOpenCv(*capture, lit, *pattern, cvd);

        // Compare on the pixels OpenCV calls lit (|white - black| > 40, as kamino410 runs it).
        int oursOnLit = 0, both = 0, agree = 0;
        cv::Mat oursMask(lit.size(), CV_8U, cv::Scalar(0));
        for (int y = 0; y < lit.rows; ++y)
            for (int x = 0; x < lit.cols; ++x) {
                if (!lit.at<uint8_t>(y, x) ||
                    !(ours.flags.at<uint8_t>(y, x) & DecodedView::kDecoded))
                    continue;
                oursMask.at<uint8_t>(y, x) = 255;
                ++oursOnLit;
                const float cu = cvd.u.at<float>(y, x);
                if (!(cu == cu))
                    continue;
                ++both;
                // OpenCV gives the projector pixel, we give a sub-pixel coordinate in it.
                agree += std::abs(ours.u.at<float>(y, x) - cu) <= 1.0f &&
                         std::abs(ours.v.at<float>(y, x) - cvd.v.at<float>(y, x)) <= 1.0f;
            }
        cv::Mat oursU, oursV;
        ours.u.copyTo(oursU);
        ours.v.copyTo(oursV);
        const auto oursOk = test::localConsistency(oursU, oursV, oursMask);
        const auto cvOk = test::localConsistency(cvd.u, cvd.v, lit);
        std::printf("capture_%d: lit %d; ours %d (%.1f %%), locally consistent %d of %d judged "
                    "(%.2f %%); OpenCV %d (%.1f %%), consistent %d of %d (%.2f %%); both %d, "
                    "agree %.3f %%\n",
                    c, litCount, oursOnLit, 100.0 * oursOnLit / litCount, oursOk.consistent,
                    oursOk.judged, 100.0 * oursOk.consistent / oursOk.judged, cvd.decoded,
                    100.0 * cvd.decoded / litCount, cvOk.consistent, cvOk.judged,
                    100.0 * cvOk.consistent / cvOk.judged, both, 100.0 * agree / both);

        EXPECT_GT(oursOnLit, 0.85 * litCount) << c;
        EXPECT_GT(oursOnLit, cvd.decoded) << c;
        EXPECT_GT(agree, 0.999 * both) << c;
        EXPECT_GT(oursOk.consistent, cvOk.consistent) << "correct pixels, capture " << c;
        EXPECT_GT(oursOk.consistent, 0.995 * oursOk.judged) << c;
        EXPECT_GT(ours.stats.precisePixels, 0.9 * ours.stats.decodedPixels) << c;
    }
}

} // namespace
} // namespace vl::structured_light
