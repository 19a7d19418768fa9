// scan_plan.h - the order in which a skin scan shows its images, shared by the output thread
// (which shows them and triggers the cameras) and the worker (which collects the frames).
//
// The spec's sequence (white, black, col 0 pos/neg, ..., row n-1 neg) with a check frame - the
// white pattern again - after every `checkEvery` patterns and at the end. The worker compares
// each check frame with the first white: a hand that moved during the scan abandons it at the
// next check, and the overlay returns at once.
#pragma once

#include <vector>

#include "hal/core/trigger_tag.h"
#include "pipeline/structured_light/gray_code_pattern.h"

namespace vl::service {

struct ScanStep {
    hal::TriggerTag::Kind kind = hal::TriggerTag::Kind::Pattern; // Pattern or Check
    int pattern = 0; // GrayCodeLayout::patternAt index (0 = white for checks)
};

class ScanPlan {
public:
    ScanPlan() = default;
    ScanPlan(const structured_light::GrayCodeLayout& layout, int checkEvery = 8)
        : layout_(layout) {
        const int n = layout.patternCount();
        for (int i = 0; i < n; ++i) {
            steps_.push_back({hal::TriggerTag::Kind::Pattern, i});
            if ((i + 1) % checkEvery == 0 || i + 1 == n)
                steps_.push_back({hal::TriggerTag::Kind::Check, 0});
        }
    }
    [[nodiscard]] const std::vector<ScanStep>& steps() const { return steps_; }
    [[nodiscard]] const structured_light::GrayCodeLayout& layout() const { return layout_; }
    [[nodiscard]] int patternCount() const { return layout_.patternCount(); }

private:
    structured_light::GrayCodeLayout layout_;
    std::vector<ScanStep> steps_;
};

} // namespace vl::service
