// gray_code_pattern.cpp - pattern arithmetic and rendering, exactly as the capture spec says.
#include "pipeline/structured_light/gray_code_pattern.h"

#include <cstdio>

namespace vl::structured_light {

GrayAxis GrayAxis::make(int dimension, int pixelsPerCode) {
    GrayAxis a;
    a.dimension = dimension;
    a.pixelsPerCode = pixelsPerCode;
    a.codes = (dimension + pixelsPerCode - 1) / pixelsPerCode;
    a.bits = 0;
    while ((1 << a.bits) < a.codes)
        ++a.bits;
    a.shift = ((1 << a.bits) - a.codes) / 2;
    return a;
}

uint32_t GrayAxis::fromGray(uint32_t gray) {
    uint32_t code = gray;
    for (uint32_t s = gray >> 1; s != 0; s >>= 1)
        code ^= s;
    return code;
}

std::string PatternId::stem() const {
    switch (kind) {
    case Kind::White:
        return "white";
    case Kind::Black:
        return "black";
    case Kind::Column:
    case Kind::Row: {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%s_%02d_%s", kind == Kind::Column ? "col" : "row", bit,
                      positive ? "pos" : "neg");
        return buf;
    }
    }
    return {};
}

std::optional<PatternId> PatternId::fromStem(const std::string& stem) {
    if (stem == "white")
        return PatternId{Kind::White, 0, true};
    if (stem == "black")
        return PatternId{Kind::Black, 0, true};
    char axis[4] = {};
    char sign[4] = {};
    int bit = -1;
    int consumed = 0;
    if (std::sscanf(stem.c_str(), "%3[a-z]_%2d_%3[a-z]%n", axis, &bit, sign, &consumed) != 3 ||
        consumed != static_cast<int>(stem.size()) || stem.size() != 10)
        return std::nullopt;
    const std::string a(axis), s(sign);
    if ((a != "col" && a != "row") || (s != "pos" && s != "neg") || bit < 0)
        return std::nullopt;
    return PatternId{a == "col" ? Kind::Column : Kind::Row, bit, s == "pos"};
}

GrayCodeLayout::GrayCodeLayout(cv::Size projectorSize, int pixelsPerCode)
    : size_(projectorSize)
    , columns_(GrayAxis::make(projectorSize.width, pixelsPerCode))
    , rows_(GrayAxis::make(projectorSize.height, pixelsPerCode)) {}

PatternId GrayCodeLayout::patternAt(int index) const {
    if (index == 0)
        return {PatternId::Kind::White, 0, true};
    if (index == 1)
        return {PatternId::Kind::Black, 0, true};
    const int i = index - 2;
    if (i < 2 * columns_.bits)
        return {PatternId::Kind::Column, i / 2, i % 2 == 0};
    const int j = i - 2 * columns_.bits;
    return {PatternId::Kind::Row, j / 2, j % 2 == 0};
}

void GrayCodeLayout::render(const PatternId& id, cv::Mat& out) const {
    out.create(size_, CV_8UC1);
    if (id.kind == PatternId::Kind::White || id.kind == PatternId::Kind::Black) {
        out.setTo(id.kind == PatternId::Kind::White ? 255 : 0);
        return;
    }
    const bool columnAxis = id.kind == PatternId::Kind::Column;
    const GrayAxis& axis = columnAxis ? columns_ : rows_;
    const uint8_t on = id.positive ? 255 : 0;
    const uint8_t off = id.positive ? 0 : 255;
    if (columnAxis) {
        auto* row0 = out.ptr<uint8_t>(0);
        for (int x = 0; x < size_.width; ++x)
            row0[x] = axis.isWhite(x, id.bit) ? on : off;
        for (int y = 1; y < size_.height; ++y)
            out.row(0).copyTo(out.row(y));
    } else {
        for (int y = 0; y < size_.height; ++y)
            out.row(y).setTo(axis.isWhite(y, id.bit) ? on : off);
    }
}

} // namespace vl::structured_light
