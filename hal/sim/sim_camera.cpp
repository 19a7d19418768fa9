// sim_camera.cpp
#include "hal/sim/sim_camera.h"

#include "hal/core/trigger_tag.h"

namespace vl::sim {

SimCamera::SimCamera(std::shared_ptr<SimRig> rig, io::View view,
                     std::shared_ptr<LightTimeline> light, hal::Clock& clock, int64_t epochNs)
    : rig_(std::move(rig))
    , view_(view)
    , light_(std::move(light))
    , clock_(clock)
    , epochNs_(epochNs) {}

std::string SimCamera::describe() const {
    return std::string("sim ") + io::viewName(view_) + " camera " +
           std::to_string(rig_->cameraSize().width) + "x" +
           std::to_string(rig_->cameraSize().height);
}

Status SimCamera::start(const hal::ExposureSettings& settings) {
    std::lock_guard lock(mutex_);
    running_ = true;
    interrupted_ = false;
    count_ = 0;
    exposureUs_ = settings.exposureUs;
    gain_ = settings.gain;
    return {};
}

void SimCamera::stop() {
    std::lock_guard lock(mutex_);
    running_ = false;
    count_ = 0;
    cv_.notify_all();
}

Status SimCamera::setExposure(const hal::ExposureSettings& settings) {
    exposureUs_ = settings.exposureUs;
    gain_ = settings.gain;
    return {};
}

void SimCamera::trigger(uint64_t tag, int64_t timeNs) {
    {
        std::lock_guard lock(mutex_);
        if (!running_)
            return;
        if (count_ == kQueue) { // the oldest trigger is lost, as on a busy sensor
            head_ = (head_ + 1) % kQueue;
            --count_;
            dropped_.fetch_add(1, std::memory_order_relaxed);
        }
        queue_[(head_ + count_) % kQueue] = {tag, timeNs};
        ++count_;
    }
    cv_.notify_one();
}

void SimCamera::interrupt() {
    std::lock_guard lock(mutex_);
    interrupted_ = true;
    cv_.notify_all();
}

Expected<hal::CaptureStatus> SimCamera::capture(hal::FrameSlot& out,
                                                std::chrono::milliseconds timeout) {
    Trigger t;
    {
        std::unique_lock lock(mutex_);
        if (!cv_.wait_for(lock, timeout, [this] { return count_ > 0 || interrupted_; }))
            return hal::CaptureStatus::Timeout;
        if (interrupted_) {
            interrupted_ = false;
            return hal::CaptureStatus::Interrupted;
        }
        t = queue_[head_];
        head_ = (head_ + 1) % kQueue;
        --count_;
    }
    const int exposureUs = exposureUs_.load();
    const double gain = gain_.load();
    const int64_t endNs = t.timeNs + static_cast<int64_t>(exposureUs) * hal::kNsPerUs;
    // The exposure must be over before its light is known: wait for the clock to pass it.
    clock_.sleepUntil(endNs);
    if (!light_->illuminationFor(t.timeNs, endNs, illumination_, scratch_)) {
        // Rendering fell so far behind that the light of this exposure is no longer known:
        // lose the frame (as a sensor overrun would) rather than render it wrongly lit.
        historyMisses_.fetch_add(1, std::memory_order_relaxed);
        return hal::CaptureStatus::Timeout;
    }
    if (hal::TriggerTag::decode(t.tag).kind == hal::TriggerTag::Kind::Nir) {
        nirFrames_.fetch_add(1, std::memory_order_relaxed);
        if (illumination_.projectorCount > 0)
            nirPolluted_.fetch_add(1, std::memory_order_relaxed);
    }
    if (out.image.size() != rig_->cameraSize() || out.image.type() != CV_8UC1)
        return Error::failed(describe() + ": frame slot is not " +
                             std::to_string(rig_->cameraSize().width) + "x" +
                             std::to_string(rig_->cameraSize().height) + " 8-bit");
    rig_->render(view_, static_cast<double>(t.timeNs - epochNs_) * 1e-9, exposureUs * 1e-6, gain,
                 illumination_, out.image);
    out.meta.sequence = ++sequence_;
    out.meta.timestampNs = t.timeNs;
    out.meta.exposureUs = exposureUs;
    out.meta.gain = static_cast<float>(gain);
    out.meta.triggerTag = t.tag;
    return hal::CaptureStatus::Frame;
}

} // namespace vl::sim
