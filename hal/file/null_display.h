// null_display.h - a projector that shows nothing, paced like a real one (display.backend =
// "null").
#pragma once

#include "hal/core/display.h"
#include "hal/core/vblank_pacer.h"

namespace vl::hal {

class NullDisplay final : public Display {
public:
    NullDisplay(Clock& clock, cv::Size size, double refreshHz)
        : size_(size)
        , refreshHz_(refreshHz)
        , pacer_(clock, refreshHz) {}

    [[nodiscard]] std::string describe() const override {
        return "null display " + std::to_string(size_.width) + "x" + std::to_string(size_.height);
    }
    [[nodiscard]] cv::Size size() const override { return size_; }
    [[nodiscard]] double refreshHz() const override { return refreshHz_; }
    Expected<FlipInfo> show(const cv::Mat&) override { return pacer_.waitForVblank(); }
    Expected<FlipInfo> blank() override { return pacer_.waitForVblank(); }

private:
    cv::Size size_;
    double refreshHz_;
    VblankPacer pacer_;
};

} // namespace vl::hal
