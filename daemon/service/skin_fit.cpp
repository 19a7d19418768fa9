// skin_fit.cpp
#include "daemon/service/skin_fit.h"

#include <utility>

namespace vl::service {

SkinFit::SkinFit(cv::Size frameSize)
    : lastNir_(frameSize)
    , pending_(frameSize)
    , reference_(frameSize) {}

void SkinFit::nirFrame(const cv::Mat& left) {
    lastNir_.setReference(left);
    haveLastNir_ = true;
}

void SkinFit::scanStarted(uint32_t scanId) {
    if (scanId == pendingScanId_ || !haveLastNir_)
        return; // a later frame of the same scan, or no NIR frame since the last scan
    std::swap(lastNir_, pending_);
    haveLastNir_ = false;
    pendingScanId_ = scanId;
}

bool SkinFit::judge(uint32_t skinScanId, const cv::Mat& left) {
    if (skinScanId == 0)
        return false;
    if (skinScanId != skinScanId_) {
        skinScanId_ = skinScanId;
        matches_ = true;
        if (skinScanId == pendingScanId_) {
            std::swap(pending_, reference_); // judged from the frame before its scan
            pendingScanId_ = 0;
        } else {
            reference_.setReference(left); // no frame before its scan: from now on
            return true;
        }
    }
    if (matches_) {
        const tracking::GlobalMotion drift = reference_.compareToReference(left);
        matches_ = drift.valid && drift.magnitudePx <= kSkinMotionPx;
    }
    return matches_;
}

} // namespace vl::service
