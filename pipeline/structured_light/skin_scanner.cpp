// skin_scanner.cpp
#include "pipeline/structured_light/skin_scanner.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <system_error>
#include <thread>

namespace vl::structured_light {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

const char* viewName(ScanView v) {
    return v == ScanView::Left ? "left" : "right";
}

std::string percent(double share) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * share);
    return buf;
}

} // namespace

SkinScanner::SkinScanner(const geometry::Rig& rig, const GrayCodeLayout& layout,
                         const StructuredLightParams& params)
    : rig_(rig)
    , layout_(layout)
    , params_(params)
    , leftDecoder_(layout, params.decoder)
    , rightDecoder_(layout, params.decoder)
    , reconstructor_(rig, layout.columns(), layout.rows(), params.reconstruction)
    , modelBuilder_(rig.left, params.model) {}

void SkinScanner::prepare() {
    // The buffers are overwritten: nothing decoded before stays usable.
    haveLeft_ = haveRight_ = leftDecoded_ = rightDecoded_ = false;
    leftDecoder_.prepare(rig_.left.size, left_);
    rightDecoder_.prepare(rig_.right.size, right_);
    reconstructor_.prepare(cloud_);
}

Status SkinScanner::decode(ScanView view, std::span<const cv::Mat> images) {
    const bool isLeft = view == ScanView::Left;
    bool& have = isLeft ? haveLeft_ : haveRight_;
    bool& decoded = isLeft ? leftDecoded_ : rightDecoded_;
    have = decoded = false;
    if (images.empty())
        return {};
    const Clock::time_point start = Clock::now();
    const cv::Size expected = isLeft ? rig_.left.size : rig_.right.size;
    if (images.front().size() != expected)
        return Error::badInput(std::string(viewName(view)) + " view: images are " +
                               std::to_string(images.front().cols) + "x" +
                               std::to_string(images.front().rows) + ", the camera is " +
                               std::to_string(expected.width) + "x" +
                               std::to_string(expected.height));
    DecodedView& out = isLeft ? left_ : right_;
    GrayCodeDecoder& decoder = isLeft ? leftDecoder_ : rightDecoder_;
    if (auto s = decoder.decode(images, out); !s)
        return s.error().in(std::string(viewName(view)) + " view");
    if (out.stats.litPixels == 0)
        return Error::badInput(std::string(viewName(view)) +
                               " view: no lit pixels (white - black below " +
                               std::to_string(params_.decoder.litMinContrast) + " everywhere)");
    const double share =
        static_cast<double>(out.stats.decodedPixels) / static_cast<double>(out.stats.litPixels);
    if (share < params_.minDecodedShare)
        return Error::badInput(std::string(viewName(view)) + " view: only " + percent(share) +
                               " of the lit pixels decode: the images do not show this layout's "
                               "patterns (or the scene moved during the scan)");
    (isLeft ? leftMs_ : rightMs_) = msSince(start);
    have = decoded = true;
    return {};
}

Expected<std::shared_ptr<const SkinModel>> SkinScanner::finish(int threads) {
    if (!haveLeft_ && !haveRight_)
        return Error::badInput("scan: no view decoded");
    report_ = {};
    report_.left = haveLeft_ ? left_.stats : DecodeStats{};
    report_.right = haveRight_ ? right_.stats : DecodeStats{};
    report_.decodeMs = (haveLeft_ ? leftMs_ : 0.0) + (haveRight_ ? rightMs_ : 0.0);
    Clock::time_point start = Clock::now();
    if (auto s = reconstructor_.reconstruct(haveLeft_ ? &left_ : nullptr,
                                            haveRight_ ? &right_ : nullptr, cloud_, threads);
        !s)
        return s.error();
    report_.reconstruction = cloud_.stats;
    report_.reconstructMs = msSince(start);
    if (cloud_.points.empty())
        return Error::failed("scan: no skin point could be triangulated");
    start = Clock::now();
    auto model = std::make_shared<const SkinModel>(modelBuilder_.build(cloud_));
    report_.modelNodes = model->validNodes();
    report_.modelMs = msSince(start);
    haveLeft_ = haveRight_ = false; // the next scan starts from scratch
    return std::shared_ptr<const SkinModel>(std::move(model));
}

Expected<std::shared_ptr<const SkinModel>>
SkinScanner::scan(std::span<const cv::Mat> left, std::span<const cv::Mat> right, int threads) {
    const Clock::time_point start = Clock::now();
    Status rightStatus;
    bool rightDone = false;
    if (threads >= 2 && !right.empty()) {
        // The right view on a thread of its own (the decoders share nothing); nothing it does
        // throws out of it.
        std::optional<std::jthread> helper;
        try {
            helper.emplace([&]() noexcept {
                try {
                    rightStatus = decode(ScanView::Right, right);
                } catch (const std::exception& e) {
                    rightStatus = Error::failed(std::string("right view: ") + e.what());
                }
            });
        } catch (const std::system_error&) {
            helper.reset(); // decoded below on this thread
        }
        const Status leftStatus = decode(ScanView::Left, left);
        if (helper) {
            helper->join();
            rightDone = true;
        }
        if (!leftStatus)
            return leftStatus.error();
    } else if (auto s = decode(ScanView::Left, left); !s) {
        return s.error();
    }
    if (!rightDone)
        rightStatus = decode(ScanView::Right, right);
    if (!rightStatus)
        return rightStatus.error();
    auto model = finish(threads);
    report_.wallMs = msSince(start);
    return model;
}

} // namespace vl::structured_light
