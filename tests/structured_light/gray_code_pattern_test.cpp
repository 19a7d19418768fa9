// Checks the pattern arithmetic against the spec's formulas, worked by hand.
#include <gtest/gtest.h>

#include "pipeline/structured_light/gray_code_pattern.h"

namespace vl::structured_light {
namespace {

TEST(GrayAxis, SpecFormulasFor1280x720) {
    // 1280 columns, mu = 1: C = 1280, n = 11, ps = (2048 - 1280) / 2 = 384.
    const GrayAxis c = GrayAxis::make(1280, 1);
    EXPECT_EQ(c.codes, 1280);
    EXPECT_EQ(c.bits, 11);
    EXPECT_EQ(c.shift, 384);
    // 720 rows, mu = 2: C = 360, n = 9, ps = (512 - 360) / 2 = 76.
    const GrayAxis r = GrayAxis::make(720, 2);
    EXPECT_EQ(r.codes, 360);
    EXPECT_EQ(r.bits, 9);
    EXPECT_EQ(r.shift, 76);
    EXPECT_EQ(r.codeOf(0), 76);
    EXPECT_EQ(r.codeOf(5), 78);
    EXPECT_DOUBLE_EQ(r.coordinateOf(78), 4.5); // stripe of pixels 4 and 5
}

TEST(GrayAxis, GrayRoundTripAndAdjacency) {
    for (uint32_t c = 0; c < 4096; ++c) {
        EXPECT_EQ(GrayAxis::fromGray(GrayAxis::toGray(c)), c);
        if (c > 0) {
            const uint32_t diff = GrayAxis::toGray(c) ^ GrayAxis::toGray(c - 1);
            EXPECT_EQ(diff & (diff - 1), 0u) << "neighbouring codes differ in one bit";
        }
    }
}

TEST(GrayCodeLayout, SequenceOrderAndStems) {
    const GrayCodeLayout layout({854, 480}, 2);
    ASSERT_EQ(layout.patternCount(), 2 + 2 * (layout.columns().bits + layout.rows().bits));
    EXPECT_EQ(layout.patternAt(0).stem(), "white");
    EXPECT_EQ(layout.patternAt(1).stem(), "black");
    EXPECT_EQ(layout.patternAt(2).stem(), "col_00_pos");
    EXPECT_EQ(layout.patternAt(3).stem(), "col_00_neg");
    EXPECT_EQ(layout.patternAt(2 + 2 * layout.columns().bits).stem(), "row_00_pos");
    for (int i = 0; i < layout.patternCount(); ++i) {
        const PatternId id = layout.patternAt(i);
        auto back = PatternId::fromStem(id.stem());
        ASSERT_TRUE(back.has_value()) << id.stem();
        EXPECT_EQ(*back, id);
    }
    EXPECT_FALSE(PatternId::fromStem("col_3_pos").has_value());
    EXPECT_FALSE(PatternId::fromStem("col_03_pos.png").has_value());
    EXPECT_FALSE(PatternId::fromStem("abc_03_pos").has_value());
}

TEST(GrayCodeLayout, RenderedPatternsDecodeToEveryPixelsStripe) {
    const GrayCodeLayout layout({200, 120}, 3);
    std::vector<cv::Mat> pos(static_cast<size_t>(layout.columns().bits));
    std::vector<cv::Mat> neg(pos.size());
    for (int k = 0; k < layout.columns().bits; ++k) {
        layout.render({PatternId::Kind::Column, k, true}, pos[static_cast<size_t>(k)]);
        layout.render({PatternId::Kind::Column, k, false}, neg[static_cast<size_t>(k)]);
    }
    for (int x = 0; x < 200; ++x) {
        uint32_t gray = 0;
        for (int k = 0; k < layout.columns().bits; ++k) {
            const bool bit = pos[static_cast<size_t>(k)].at<uint8_t>(7, x) >
                             neg[static_cast<size_t>(k)].at<uint8_t>(7, x);
            gray = (gray << 1) | (bit ? 1u : 0u);
        }
        const int code = static_cast<int>(GrayAxis::fromGray(gray));
        ASSERT_TRUE(layout.columns().isUsedCode(code));
        EXPECT_NEAR(layout.columns().coordinateOf(code), x, 1.0) << "x=" << x;
        EXPECT_EQ(code, x / 3 + layout.columns().shift);
    }
}

} // namespace
} // namespace vl::structured_light
