// skin_fit.cpp
#include "daemon/service/skin_fit.h"

#include <utility>

namespace vl::service {

SkinFit::SkinFit(cv::Size frameSize, bool keepPairs)
    : lastNir_(frameSize)
    , pending_(frameSize)
    , reference_(frameSize)
    , keepPairs_(keepPairs) {
    if (!keepPairs_)
        return;
    for (NirPair* p : {&lastPair_, &pendingPair_, &referencePair_}) {
        p->left.create(frameSize, CV_8UC1);
        p->right.create(frameSize, CV_8UC1);
    }
}

void SkinFit::nirFrame(const cv::Mat& left, const cv::Mat& right) {
    lastNir_.setReference(left);
    haveLastNir_ = true;
    // Only 8-bit pairs at the frame size are kept (the tracker reads 8-bit frames; anything
    // else would make copyTo reallocate).
    lastPairValid_ = keepPairs_ && left.type() == CV_8UC1 && right.type() == CV_8UC1 &&
                     left.size() == lastPair_.left.size() && right.size() == lastPair_.right.size();
    if (lastPairValid_) {
        left.copyTo(lastPair_.left);
        right.copyTo(lastPair_.right);
    }
}

void SkinFit::scanStarted(uint32_t scanId) {
    if (scanId == pendingScanId_ || !haveLastNir_)
        return; // a later frame of the same scan, or no NIR frame since the last scan
    std::swap(lastNir_, pending_);
    std::swap(lastPair_, pendingPair_);
    pendingPairValid_ = lastPairValid_;
    haveLastNir_ = false;
    lastPairValid_ = false;
    pendingScanId_ = scanId;
}

bool SkinFit::judge(uint32_t skinScanId, const cv::Mat& left) {
    drift_ = {};
    if (skinScanId == 0)
        return false;
    if (skinScanId != skinScanId_) {
        skinScanId_ = skinScanId;
        matches_ = true;
        if (skinScanId == pendingScanId_) {
            std::swap(pending_, reference_); // judged from the frame before its scan
            std::swap(pendingPair_, referencePair_);
            haveReferencePair_ = pendingPairValid_;
            pendingScanId_ = 0;
        } else {
            reference_.setReference(left); // no frame before its scan: from now on
            haveReferencePair_ = false;
            return true;
        }
    }
    // Measured on every frame, also once the skin is stale: the 2D overlay follows the hand by it.
    drift_ = reference_.compareToReference(left);
    if (matches_)
        matches_ = drift_.explains(tracking::kMaxTranslationResidual) &&
                   drift_.magnitudePx <= kSkinMotionPx;
    return matches_;
}

const NirPair* SkinFit::scanPair() const {
    return haveReferencePair_ ? &referencePair_ : nullptr;
}

void SkinFit::handOver(OverlayContext& context) const {
    if (drift_.valid)
        context.handShiftPx = drift_.shiftPx;
    if (const NirPair* pair = scanPair()) {
        context.scanLeft = &pair->left;
        context.scanRight = &pair->right;
    }
}

} // namespace vl::service
