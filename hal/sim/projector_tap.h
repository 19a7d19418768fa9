// projector_tap.h - a display that passes every flip on to the light timeline, so that the
// simulated cameras see what the projector shows. Wraps the real output (png, null).
#pragma once

#include <memory>

#include "hal/core/display.h"
#include "hal/sim/light_timeline.h"

namespace vl::sim {

class ProjectorTap final : public hal::Display {
public:
    ProjectorTap(std::unique_ptr<hal::Display> inner, std::shared_ptr<LightTimeline> light)
        : inner_(std::move(inner))
        , light_(std::move(light)) {}

    [[nodiscard]] std::string describe() const override { return inner_->describe(); }
    [[nodiscard]] cv::Size size() const override { return inner_->size(); }
    [[nodiscard]] double refreshHz() const override { return inner_->refreshHz(); }
    Expected<hal::FlipInfo> show(const cv::Mat& frame) override {
        auto f = inner_->show(frame);
        if (f)
            light_->projectorFlipped(f->vblankNs, &frame);
        return f;
    }
    Expected<hal::FlipInfo> blank() override {
        auto f = inner_->blank();
        if (f)
            light_->projectorFlipped(f->vblankNs, nullptr);
        return f;
    }

private:
    std::unique_ptr<hal::Display> inner_;
    std::shared_ptr<LightTimeline> light_;
};

} // namespace vl::sim
