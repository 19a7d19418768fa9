// replay_camera.h - a camera that plays one view of a capture directory
// (camera.backend = "replay", shared/spec/capture-format.md).
//
// NIR frames are served in order at replay_fps (looping); when triggered for a scan pattern it
// serves that view's Gray-code image of the pattern the projector shows (the tag says which),
// so the daemon's SCAN mode runs on recorded data. All images are loaded at open(), so capture()
// never touches the disk.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <vector>

#include "hal/core/camera.h"
#include "hal/core/clock.h"
#include "hal/io/capture_dir.h"

namespace vl::hal {

class ReplayCamera final : public Camera {
public:
    // Loads the view's NIR frames and Gray-code images; errors name the file.
    static Expected<std::unique_ptr<ReplayCamera>> open(const io::Capture& capture, io::View view,
                                                        Clock& clock, double fps, bool triggered);

    [[nodiscard]] std::string describe() const override;
    [[nodiscard]] cv::Size size() const override { return size_; }
    Status start(const ExposureSettings& settings) override;
    void stop() override;
    Status setExposure(const ExposureSettings&) override { return {}; }
    Expected<CaptureStatus> capture(FrameSlot& out, std::chrono::milliseconds timeout) override;
    void trigger(uint64_t tag, int64_t timeNs) override;
    [[nodiscard]] bool isTriggered() const override { return triggered_; }
    void interrupt() override;

    ReplayCamera(std::string name, cv::Size size, std::vector<cv::Mat> nir,
                 std::vector<cv::Mat> gray, Clock& clock, double fps, bool triggered);

private:
    [[nodiscard]] const cv::Mat& imageFor(uint64_t tag, int64_t timeNs) const;

    std::string name_;
    cv::Size size_;
    std::vector<cv::Mat> nir_;
    std::vector<cv::Mat> gray_; // GrayCodeLayout::patternAt order; empty without gray/
    Clock& clock_;
    double fps_;
    bool triggered_;
    int64_t startNs_ = 0;
    uint64_t sequence_ = 0;

    std::mutex mutex_;
    std::condition_variable cv_;
    bool hasTrigger_ = false;
    uint64_t tag_ = 0;
    int64_t triggerNs_ = 0;
    bool interrupted_ = false;
    int64_t nextFreeNs_ = 0;
};

} // namespace vl::hal
