// libcamera_camera.h - a camera through libcamera 0.0.3 (camera.backend = "libcamera"): CSI
// sensors behind an ISP or a simple pipeline, UVC cameras, vimc in the tests.
//
// The camera is picked by id (camera.left/right; `veinlight list-devices` prints the ids) or
// as the first/second found. One stream of the configured size: a mono or raw format where the
// sensor offers one (R8, R10, R10_CSI2P; Raw role first), else the best for gray from the
// video role (YUV luma, RGB), or camera.pixel_format. Frame buffers come from a
// FrameBufferAllocator once and are mapped once; each request is recycled
// (reuse(ReuseBuffers)) after its frame was converted into the caller's slot. ExposureTime,
// AnalogueGain and FrameDurationLimits (and AeEnable off) are set where the camera has them,
// on the next request after setExposure(). SensorTimestamp stamps the frame.
//
// A camera whose device vanished (unbound, unplugged) is seen within 100 ms through a video
// node of its own (see sentinel_), and is not stopped (libcamera 0.0.3 would abort) but left to
// the manager (LibcameraManager::abandon), which then enumerates again so the camera can come
// back. libcamera's thread only puts completed requests into a fixed mailbox (request_mailbox.h);
// capture() takes the newest, counts the ones it skips, and queues them all again. A request
// cancelled while running, a camera libcamera reports disconnected, or a frame that does not
// come (the capture thread's timeout) end in stop() + start() with back-off; start() then
// acquires the camera anew, by id, through the shared manager.
//
// libcamera 0.0.3 cannot trigger a sensor: isTriggered() is false. With a GPIO trigger line
// wired to the sensors (externalTrigger), frames are tagged with the newest trigger before
// their SensorTimestamp.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <libcamera/controls.h>
#include <libcamera/stream.h>

#include "hal/core/camera.h"
#include "hal/core/clock.h"
#include "hal/core/gray_converter.h"
#include "hal/core/memory_map.h"
#include "hal/core/trigger_history.h"
#include "hal/core/unique_fd.h"
#include "hal/libcamera/libcamera_manager.h"
#include "hal/libcamera/request_mailbox.h"

namespace libcamera {
class Camera;
class CameraConfiguration;
class FrameBufferAllocator;
class Request;
} // namespace libcamera

namespace vl::hal {

struct LibcameraCameraOptions {
    std::string key = "camera.left"; // the config key naming the camera, for messages
    std::string id;                  // libcamera camera id; "" = by index
    int index = 0;
    cv::Size size{1280, 1024};
    std::string pixelFormat = "auto"; // a libcamera format name ("R8", "YUYV") or auto
    int bufferCount = 4;
    bool externalTrigger = false;
};

class LibcameraCamera final : public Camera {
public:
    // Acquires and configures the camera (so that a wrong id, size or format is reported at
    // start-up, naming the key); streaming starts with start().
    static Expected<std::unique_ptr<LibcameraCamera>> open(const LibcameraCameraOptions& options,
                                                           Clock& clock);
    ~LibcameraCamera() override;

    [[nodiscard]] std::string describe() const override;
    [[nodiscard]] cv::Size size() const override { return options_.size; }
    Status start(const ExposureSettings& settings) override;
    void stop() override;
    Status setExposure(const ExposureSettings& settings) override;
    Expected<CaptureStatus> capture(FrameSlot& out, std::chrono::milliseconds timeout) override;
    void trigger(uint64_t tag, int64_t timeNs) override;
    void interrupt() override;

    [[nodiscard]] const std::string& cameraId() const { return id_; }
    [[nodiscard]] const std::string& formatName() const { return converter_.layout().name; }
    [[nodiscard]] uint64_t skipped() const { return skipped_; }
    // Which of ExposureTime, AnalogueGain, FrameDurationLimits the camera takes.
    [[nodiscard]] std::string controlsApplied() const;

    LibcameraCamera(const LibcameraCameraOptions& options, Clock& clock,
                    std::shared_ptr<LibcameraManager> manager);

private:
    struct Mapped {
        MemoryMap map;
        const uint8_t* plane = nullptr; // first plane inside the mapping
        size_t length = 0;
    };

    Status acquireAndConfigure();
    Status startStreaming();
    void release();
    void requeue(libcamera::Request* r);
    void applyControls(libcamera::ControlList& controls);
    void onRequestCompleted(libcamera::Request* r); // libcamera's thread
    void onDisconnected();                          // libcamera's thread
    [[nodiscard]] bool deviceGone() const;
    [[nodiscard]] std::string where() const;

    LibcameraCameraOptions options_;
    Clock& clock_;
    std::shared_ptr<LibcameraManager> manager_;
    std::shared_ptr<libcamera::Camera> camera_;
    std::unique_ptr<libcamera::CameraConfiguration> config_;
    libcamera::Stream* stream_ = nullptr;
    std::unique_ptr<libcamera::FrameBufferAllocator> allocator_;
    std::vector<std::unique_ptr<libcamera::Request>> requests_;
    std::vector<Mapped> mapped_; // by buffer cookie
    RequestMailbox mailbox_;
    GrayConverter converter_;
    std::string id_;
    // One of the camera's video nodes, opened by us: once its device is unregistered every
    // ioctl on it fails with ENODEV, even if a new device takes the same node. libcamera 0.0.3
    // only learns of vanished devices for UVC cameras (through udev); this tells us for all.
    UniqueFd sentinel_;
    std::string sentinelPath_;
    bool running_ = false;
    std::atomic<bool> disconnected_{false};

    bool hasExposure_ = false, hasGain_ = false, hasFrameDuration_ = false, hasAe_ = false;
    ExposureSettings exposure_;
    bool controlsPending_ = true;
    TriggerHistory triggers_;

    uint64_t lastSequence_ = 0;
    uint64_t sessionBase_ = 1;
    uint32_t driverFirst_ = 0;
    bool firstFrame_ = true;
    uint64_t skipped_ = 0;
    bool loggedControls_ = false;
};

} // namespace vl::hal
