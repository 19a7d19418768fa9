// v4l2_camera.h - a camera on plain V4L2 (camera.backend = "v4l2"): for sensors and bridges
// without a libcamera pipeline (USB/UVC NIR cameras, simple CSI receivers, vivid in the tests).
//
// MMAP streaming with a few buffers mapped once; each capture() polls the node with the
// timeout (and an eventfd, so interrupt() wakes it), dequeues the newest frame, converts it to
// 8-bit gray into the caller's slot and queues the buffer again: no allocation per frame.
// Formats: GREY, Y10, Y12, Y16, Y10P, YUYV/UYVY, NV12 and other YUV (luma), RGB, Bayer; mono is
// preferred, camera.pixel_format forces one. Single- and multi-planar capture nodes.
//
// Free-running: V4L2 has no trigger API. When the sensor's trigger input is wired to
// gpio.trigger (externalTrigger), each frame is tagged with the newest trigger before it.
//
// A device that vanishes (unbound, unplugged) makes poll() report an error at once, so
// capture() fails within a frame and the capture thread marks the camera lost; stop() closes
// the node and start() looks the device up again by what camera.left/right says, so a device
// that comes back under another /dev/videoN is found by its card, bus or node name.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "hal/core/camera.h"
#include "hal/core/clock.h"
#include "hal/core/gray_converter.h"
#include "hal/core/memory_map.h"
#include "hal/core/trigger_history.h"
#include "hal/core/unique_fd.h"

namespace vl::hal {

struct V4l2CameraOptions {
    std::string key = "camera.left"; // the config key naming the device, for messages
    std::string device;              // path, card, bus info or node name; "" = by index
    int index = 0;                   // with an empty device: 0 = first usable node, 1 = second
    cv::Size size{1280, 1024};
    std::string pixelFormat = "auto"; // a fourcc ("GREY", "Y16") or auto (the best for gray)
    int bufferCount = 4;
    bool externalTrigger = false; // the sensor is triggered by gpio.trigger
};

class V4l2Camera final : public Camera {
public:
    // Finds the device and checks that it delivers the configured size in a usable format.
    // Errors name the key and the device and list what there is.
    static Expected<std::unique_ptr<V4l2Camera>> open(const V4l2CameraOptions& options,
                                                      Clock& clock);
    ~V4l2Camera() override;

    [[nodiscard]] std::string describe() const override;
    [[nodiscard]] cv::Size size() const override { return options_.size; }
    Status start(const ExposureSettings& settings) override;
    void stop() override;
    Status setExposure(const ExposureSettings& settings) override;
    Expected<CaptureStatus> capture(FrameSlot& out, std::chrono::milliseconds timeout) override;
    void trigger(uint64_t tag, int64_t timeNs) override;
    void interrupt() override;

    [[nodiscard]] const std::string& devicePath() const { return path_; }
    [[nodiscard]] const std::string& formatName() const { return converter_.layout().name; }
    [[nodiscard]] bool multiplanar() const { return multiplanar_; }

    V4l2Camera(const V4l2CameraOptions& options, Clock& clock, UniqueFd wake);

private:
    struct Buffer {
        MemoryMap map;
        size_t offset = 0; // of the first plane in the mapping
    };
    struct Controls { // the controls this device has (0 = absent)
        uint32_t exposureAuto = 0, exposureAbsolute = 0, autogain = 0, gain = 0;
        int32_t gainDefault = 0, gainMin = 0, gainMax = 0;
        int32_t exposureMin = 0, exposureMax = 0;
    };

    Status openDevice(); // resolve, open, set the format (not streaming)
    Status startStreaming();
    void closeDevice();
    Status applyExposure(const ExposureSettings& s);
    void findControls();
    [[nodiscard]] std::string where() const; // "camera.left /dev/video0"
    Error deviceError(const char* what, int err) const;

    V4l2CameraOptions options_;
    Clock& clock_;
    UniqueFd wake_; // eventfd: interrupt() writes, capture() polls it
    UniqueFd fd_;
    std::string path_, name_;
    bool multiplanar_ = false;
    uint32_t bufType_ = 0;
    GrayConverter converter_;
    std::vector<Buffer> buffers_;
    bool streaming_ = false;
    Controls controls_;
    ExposureSettings exposure_;
    TriggerHistory triggers_;

    uint64_t lastSequence_ = 0; // last sequence handed out (strictly increasing over restarts)
    uint64_t sessionBase_ = 1;  // sequence of this streaming session's first frame
    uint32_t driverFirst_ = 0;  // the driver's sequence of that frame
    bool firstFrame_ = true;
    bool loggedTimestamp_ = false;
    bool loggedControls_ = false;
};

} // namespace vl::hal
