// Decoding synthetic captures whose projector coordinate per camera pixel is known exactly.
#include <cmath>

#include <gtest/gtest.h>

#include "pipeline/structured_light/gray_code_decoder.h"
#include "tests/structured_light/synthetic_scan.h"

namespace vl::structured_light {
namespace {

using test::SampleHit;
using test::SyntheticOptions;

// An affine camera -> projector map: u = u0 + a x + b y, v = v0 + c x + d y.
test::SampleMapping affineMap(cv::Matx23d m, cv::Size projector, double reflectance = 1.0) {
    return [=](cv::Point2d p) -> std::optional<SampleHit> {
        const cv::Point2d q(m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2),
                            m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2));
        if (q.x < -0.5 || q.y < -0.5 || q.x >= projector.width - 0.5 ||
            q.y >= projector.height - 0.5)
            return std::nullopt;
        return SampleHit{q, reflectance};
    };
}

struct Errors {
    int decoded = 0, precise = 0, wrong = 0, truthLit = 0;
    double rmsU = 0, rmsV = 0, maxU = 0, maxV = 0;
};

// Compares decoded coordinates with the map at pixel centres; `wrong` counts pixels more than
// one stripe off (a wrong code), the RMS is over precise pixels that are not wrong.
Errors compare(const DecodedView& d, const cv::Matx23d& m, int mu, cv::Rect truthLit) {
    Errors e;
    double su = 0, sv = 0;
    for (int y = 0; y < d.u.rows; ++y)
        for (int x = 0; x < d.u.cols; ++x) {
            if (truthLit.contains({x, y}))
                ++e.truthLit;
            const uint8_t f = d.flags.at<uint8_t>(y, x);
            if (!(f & DecodedView::kDecoded))
                continue;
            ++e.decoded;
            const double tu = m(0, 0) * x + m(0, 1) * y + m(0, 2);
            const double tv = m(1, 0) * x + m(1, 1) * y + m(1, 2);
            const double eu = d.u.at<float>(y, x) - tu, ev = d.v.at<float>(y, x) - tv;
            if (std::abs(eu) > mu || std::abs(ev) > mu) {
                ++e.wrong;
                continue;
            }
            if ((f & DecodedView::kUPrecise) && (f & DecodedView::kVPrecise)) {
                ++e.precise;
                su += eu * eu;
                sv += ev * ev;
                e.maxU = std::max(e.maxU, std::abs(eu));
                e.maxV = std::max(e.maxV, std::abs(ev));
            }
        }
    e.rmsU = std::sqrt(su / std::max(1, e.precise));
    e.rmsV = std::sqrt(sv / std::max(1, e.precise));
    return e;
}

TEST(GrayCodeDecoder, SubStripePrecisionOnAnAffineView) {
    const GrayCodeLayout layout({320, 200}, 2);
    const cv::Size cam(400, 300);
    // 1.2 camera pixels per projector pixel, slightly rotated; the projector fills the view
    // except a margin, so the unlit border is also tested.
    const cv::Matx23d m(0.83, 0.03, -10.0, -0.02, 0.8, -20.0);
    SyntheticOptions o;
    const auto images = test::renderSequence(layout, cam, affineMap(m, layout.projectorSize()), o);
    GrayCodeDecoder decoder(layout, DecoderParams{});
    DecodedView d;
    ASSERT_TRUE(decoder.decode(images, d).ok());
    const Errors e = compare(d, m, 2, {});
    EXPECT_GT(d.stats.decodedPixels, 0.97 * d.stats.litPixels);
    EXPECT_GT(e.precise, 0.97 * e.decoded);
    EXPECT_EQ(e.wrong, 0);
    // Quantisation alone (stripe centre) would give 2 / sqrt(12) = 0.58 projector pixels RMS.
    EXPECT_LT(e.rmsU, 0.05) << "max " << e.maxU;
    EXPECT_LT(e.rmsV, 0.05) << "max " << e.maxV;
    // Unlit pixels (outside the projector's footprint) are not lit and not decoded.
    const double u0 = m(0, 0) * 0 + m(0, 2);
    EXPECT_LT(u0, -0.5);
    EXPECT_EQ(d.lit.at<uint8_t>(0, 0), 0);
    EXPECT_EQ(d.flags.at<uint8_t>(0, 0), 0);
    EXPECT_TRUE(std::isnan(d.u.at<float>(0, 0)));
}

TEST(GrayCodeDecoder, ColumnsAlongImageRowsAndMirroredCodes) {
    // The projector turned by 90 degrees and mirrored: columns change along camera y, and the
    // codes decrease along the scan. The decoder finds the direction itself.
    const GrayCodeLayout layout({256, 160}, 1);
    const cv::Size cam(200, 300);
    const cv::Matx23d m(0.0, 0.9, -5.0, -0.8, 0.0, 165.0);
    const auto images =
        test::renderSequence(layout, cam, affineMap(m, layout.projectorSize()), SyntheticOptions{});
    GrayCodeDecoder decoder(layout, DecoderParams{});
    DecodedView d;
    ASSERT_TRUE(decoder.decode(images, d).ok());
    const Errors e = compare(d, m, 1, {});
    EXPECT_GT(d.stats.decodedPixels, 0.95 * d.stats.litPixels);
    EXPECT_EQ(e.wrong, 0);
    EXPECT_LT(e.rmsU, 0.05);
    EXPECT_LT(e.rmsV, 0.05);
}

TEST(GrayCodeDecoder, AdaptiveThresholdKeepsDarkSkinThatAFixedOneLoses) {
    // Low reflectance (dark skin, a vein, a dim projector): white - black about 35 levels.
    const GrayCodeLayout layout({320, 200}, 2);
    const cv::Size cam(300, 200);
    const cv::Matx23d m(0.9, 0.0, 10.0, 0.0, 0.9, 5.0);
    SyntheticOptions o;
    o.whiteLevel = 200.0 * 0.18;
    const auto images = test::renderSequence(layout, cam, affineMap(m, layout.projectorSize()), o);
    DecodedView adaptive, fixed;
    ASSERT_TRUE(GrayCodeDecoder(layout, DecoderParams{}).decode(images, adaptive).ok());
    DecoderParams paper; // the seed paper's fixed threshold
    paper.bitMinContrast = 50;
    paper.bitRelativeContrast = 0.0;
    paper.separateGlobalLight = false;
    ASSERT_TRUE(GrayCodeDecoder(layout, paper).decode(images, fixed).ok());
    EXPECT_GT(adaptive.stats.decodedPixels, 0.95 * adaptive.stats.litPixels);
    EXPECT_LT(fixed.stats.decodedPixels, 0.05 * adaptive.stats.decodedPixels);
    const Errors e = compare(adaptive, m, 2, {});
    EXPECT_EQ(e.wrong, 0);
    EXPECT_LT(e.rmsU, 0.1);
}

TEST(GrayCodeDecoder, NoiseMakesPixelsUndecodedRatherThanWrong) {
    const GrayCodeLayout layout({320, 200}, 2);
    const cv::Size cam(300, 200);
    const cv::Matx23d m(0.9, 0.0, 10.0, 0.0, 0.9, 5.0);
    SyntheticOptions o;
    o.whiteLevel = 40.0;
    o.noiseSigma = 6.0; // SNR of a bit about 5
    const auto images = test::renderSequence(layout, cam, affineMap(m, layout.projectorSize()), o);
    DecodedView d;
    ASSERT_TRUE(GrayCodeDecoder(layout, DecoderParams{}).decode(images, d).ok());
    const Errors e = compare(d, m, 2, {});
    EXPECT_GT(d.stats.decodedPixels, 0.5 * d.stats.litPixels);
    EXPECT_LT(e.wrong, 0.002 * e.decoded) << e.wrong << " wrong of " << e.decoded;
}

TEST(GrayCodeDecoder, ScatteredLightIsSeparated) {
    // Strong, wide subsurface scattering (global light equal to half the mean projected light)
    // plus blur: pos/neg differences of the coarse bits are dominated by where light scatters.
    const GrayCodeLayout layout({320, 200}, 2);
    const cv::Size cam(300, 200);
    const cv::Matx23d m(0.9, 0.0, 10.0, 0.0, 0.9, 5.0);
    SyntheticOptions o;
    o.globalFraction = 0.8;
    o.globalRadiusPx = 12.0;
    o.blurSigmaPx = 1.0;
    const auto images = test::renderSequence(layout, cam, affineMap(m, layout.projectorSize()), o);
    DecodedView d;
    ASSERT_TRUE(GrayCodeDecoder(layout, DecoderParams{}).decode(images, d).ok());
    const Errors e = compare(d, m, 2, {});
    EXPECT_GT(d.stats.decodedPixels, 0.9 * d.stats.litPixels);
    EXPECT_LT(e.wrong, 0.001 * e.decoded);
    EXPECT_LT(e.rmsU, 0.08);
}

TEST(GrayCodeDecoder, ReusedDecoderGivesTheSameResult) {
    const GrayCodeLayout layout({128, 96}, 1);
    const cv::Size cam(160, 120);
    const cv::Matx23d m(0.85, 0.0, -4.0, 0.0, 0.85, -2.0);
    const auto images =
        test::renderSequence(layout, cam, affineMap(m, layout.projectorSize()), SyntheticOptions{});
    GrayCodeDecoder decoder(layout, DecoderParams{});
    DecodedView a, b;
    ASSERT_TRUE(decoder.decode(images, a).ok());
    const uchar* bufferBefore = a.u.data;
    ASSERT_TRUE(decoder.decode(images, a).ok());
    EXPECT_EQ(a.u.data, bufferBefore) << "outputs are reused, not reallocated";
    ASSERT_TRUE(GrayCodeDecoder(layout, DecoderParams{}).decode(images, b).ok());
    EXPECT_EQ(cv::countNonZero(a.cell != b.cell), 0);
    cv::Mat same;
    cv::compare(a.u, b.u, same, cv::CMP_EQ);
    EXPECT_EQ(cv::countNonZero(same), a.stats.decodedPixels);
}

TEST(GrayCodeDecoder, RejectsMalformedSequences) {
    const GrayCodeLayout layout({64, 32}, 1);
    GrayCodeDecoder decoder(layout, DecoderParams{});
    DecodedView d;
    std::vector<cv::Mat> images(static_cast<size_t>(layout.patternCount()),
                                cv::Mat(20, 30, CV_8UC1, cv::Scalar(0)));
    std::vector<cv::Mat> tooFew(images.begin(), images.end() - 1);
    auto s = decoder.decode(tooFew, d);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().kind, ErrorKind::BadInput);
    images[5] = cv::Mat(21, 30, CV_8UC1, cv::Scalar(0));
    s = decoder.decode(images, d);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("image 5"), std::string::npos) << s.error().message;
    images[5] = cv::Mat(20, 30, CV_16UC1, cv::Scalar(0));
    EXPECT_FALSE(decoder.decode(images, d).ok());
    images[5] = cv::Mat(20, 30, CV_8UC1, cv::Scalar(0));
    ASSERT_TRUE(decoder.decode(images, d).ok()); // all black: valid input, nothing lit
    EXPECT_EQ(d.stats.litPixels, 0);
    EXPECT_EQ(d.stats.decodedPixels, 0);
}

} // namespace
} // namespace vl::structured_light
