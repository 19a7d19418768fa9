// replay_camera.cpp
#include "hal/replay/replay_camera.h"

#include "hal/core/trigger_tag.h"

namespace vl::hal {

Expected<std::unique_ptr<ReplayCamera>> ReplayCamera::open(const io::Capture& capture,
                                                           io::View view, Clock& clock, double fps,
                                                           bool triggered) {
    std::vector<cv::Mat> nir;
    for (int f : capture.nirFrames) {
        auto img = io::loadNir(capture, view, f);
        if (!img)
            return img.error();
        nir.push_back(*img);
    }
    std::vector<cv::Mat> gray;
    if (capture.gray && capture.hasGrayView(view)) {
        auto g = io::loadGray(capture, view);
        if (!g)
            return g.error();
        gray = std::move(*g);
    }
    if (nir.empty() && gray.empty())
        return Error::badInput(capture.root.string() + ": no images for the " + io::viewName(view) +
                               " view");
    const cv::Size size = !nir.empty() ? nir.front().size() : gray.front().size();
    for (const auto* set : {&nir, &gray})
        for (const cv::Mat& m : *set)
            if (m.size() != size)
                return Error::badInput(capture.root.string() + ": " + io::viewName(view) +
                                       " images differ in size");
    const std::string name =
        "replay " + std::string(io::viewName(view)) + " " + capture.root.string();
    return std::make_unique<ReplayCamera>(name, size, std::move(nir), std::move(gray), clock, fps,
                                          triggered);
}

ReplayCamera::ReplayCamera(std::string name, cv::Size size, std::vector<cv::Mat> nir,
                           std::vector<cv::Mat> gray, Clock& clock, double fps, bool triggered)
    : name_(std::move(name))
    , size_(size)
    , nir_(std::move(nir))
    , gray_(std::move(gray))
    , clock_(clock)
    , fps_(fps)
    , triggered_(triggered) {}

std::string ReplayCamera::describe() const {
    return name_;
}

Status ReplayCamera::start(const ExposureSettings&) {
    std::lock_guard lock(mutex_);
    startNs_ = clock_.nowNs();
    nextFreeNs_ = startNs_;
    hasTrigger_ = false;
    interrupted_ = false;
    return {};
}

void ReplayCamera::stop() {
    std::lock_guard lock(mutex_);
    hasTrigger_ = false;
}

void ReplayCamera::trigger(uint64_t tag, int64_t timeNs) {
    if (!triggered_)
        return;
    {
        std::lock_guard lock(mutex_);
        hasTrigger_ = true; // a replay camera is never busy: the newest trigger wins
        tag_ = tag;
        triggerNs_ = timeNs;
    }
    cv_.notify_one();
}

void ReplayCamera::interrupt() {
    std::lock_guard lock(mutex_);
    interrupted_ = true;
    cv_.notify_all();
}

const cv::Mat& ReplayCamera::imageFor(uint64_t tag, int64_t timeNs) const {
    const TriggerTag t = TriggerTag::decode(tag);
    if (!gray_.empty()) {
        if (t.kind == TriggerTag::Kind::Pattern && t.pattern < gray_.size())
            return gray_[t.pattern];
        if (t.kind == TriggerTag::Kind::Check)
            return gray_[0]; // the white pattern
    }
    if (nir_.empty())
        return gray_[1]; // a gray-only capture: the black frame stands in for NIR
    const auto index = static_cast<size_t>(static_cast<double>(timeNs - startNs_) * 1e-9 * fps_);
    return nir_[index % nir_.size()];
}

Expected<CaptureStatus> ReplayCamera::capture(FrameSlot& out, std::chrono::milliseconds timeout) {
    uint64_t tag = 0;
    int64_t t = 0;
    if (triggered_) {
        std::unique_lock lock(mutex_);
        if (!cv_.wait_for(lock, timeout, [this] { return hasTrigger_ || interrupted_; }))
            return CaptureStatus::Timeout;
        if (interrupted_) {
            interrupted_ = false;
            return CaptureStatus::Interrupted;
        }
        hasTrigger_ = false;
        tag = tag_;
        t = triggerNs_;
    } else {
        const int64_t period = static_cast<int64_t>(1e9 / fps_);
        {
            std::unique_lock lock(mutex_);
            const auto wait = std::chrono::nanoseconds(nextFreeNs_ - clock_.nowNs());
            if (cv_.wait_for(lock, std::min<std::chrono::nanoseconds>(wait, timeout),
                             [this] { return interrupted_; })) {
                interrupted_ = false;
                return CaptureStatus::Interrupted;
            }
        }
        if (clock_.nowNs() < nextFreeNs_)
            return CaptureStatus::Timeout;
        t = nextFreeNs_;
        nextFreeNs_ += period;
    }
    const cv::Mat& img = imageFor(tag, t);
    if (out.image.size() != img.size() || out.image.type() != img.type())
        return Error::failed(name_ + ": frame slot does not match the capture's image size");
    img.copyTo(out.image);
    out.meta.sequence = ++sequence_;
    out.meta.timestampNs = t;
    out.meta.triggerTag = tag;
    out.meta.exposureUs = 0;
    out.meta.gain = 1.0f;
    return CaptureStatus::Frame;
}

} // namespace vl::hal
