// libcamera_manager.h - the process's one libcamera CameraManager, shared by both cameras and
// by `veinlight list-devices`.
//
// libcamera allows one CameraManager per process. It learns of cameras that come and go from
// udev; where there is no udev daemon (the hil VM, minimal images) it never does, so a camera
// that was unbound and bound again stays unknown. The manager therefore starts afresh (a new
// CameraManager enumerates again) when a camera is asked for that it does not know, or after a
// camera failed in a way that means the device went away, but only while no camera of this
// process is held: it never pulls a running camera from under the other side.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pipeline/base/expected.h"

namespace libcamera {
class Camera;
class CameraConfiguration;
class CameraManager;
class FrameBufferAllocator;
class Request;
} // namespace libcamera

namespace vl::hal {

struct LibcameraCameraInfo {
    std::string id;
    std::string model; // the sensor's name, if libcamera knows it
    // Per stream role: "raw: SBGGR10 R10 (64x64)-(1920x1080)/(+2,+2)", "video: ...".
    std::vector<std::string> streams;
};

class LibcameraManager {
public:
    // The shared instance (started on first use); errors say why libcamera did not start.
    static Expected<std::shared_ptr<LibcameraManager>> instance();
    ~LibcameraManager();
    LibcameraManager(const LibcameraManager&) = delete;
    LibcameraManager& operator=(const LibcameraManager&) = delete;

    // Finds and acquires (exclusively) the camera `id`, or with an empty id the `index`-th
    // camera. `key` names the config key in errors, which list the cameras there are.
    Expected<std::shared_ptr<libcamera::Camera>> acquire(const std::string& id, int index,
                                                         const std::string& key);
    // Releases a camera acquire() gave; the pointer is reset.
    void release(std::shared_ptr<libcamera::Camera>& camera);
    // The device list may be out of date (a camera vanished); enumerate again when possible.
    void markStale();
    // The V4L2 capture nodes libcamera drives for `camera` (/dev/videoN).
    std::vector<std::string> videoNodes(const std::shared_ptr<libcamera::Camera>& camera);

    // What is left of a running camera whose device vanished. libcamera 0.0.3 aborts in
    // Camera::stop() on it (and frees nothing without stop()), so it is kept here, never
    // stopped, and the camera no longer counts as held: a fresh enumeration can replace it.
    struct Abandoned {
        std::shared_ptr<libcamera::Camera> camera;
        std::unique_ptr<libcamera::FrameBufferAllocator> allocator;
        std::vector<std::unique_ptr<libcamera::Request>> requests;
        std::unique_ptr<libcamera::CameraConfiguration> config;
        Abandoned();
        Abandoned(Abandoned&&) noexcept;
        ~Abandoned();
    };
    void abandon(Abandoned remains);

    // The cameras there are; with `streams`, the formats and sizes each role offers.
    std::vector<LibcameraCameraInfo> cameras(bool streams = false);

    LibcameraManager();

private:
    Status startLocked();
    std::string listingLocked() const;

    std::mutex mutex_;
    // Declared before the manager, so destroyed after it: their threads are gone by then.
    std::vector<Abandoned> abandoned_;
    std::unique_ptr<libcamera::CameraManager> manager_;
    int held_ = 0;
    bool stale_ = false;
};

} // namespace vl::hal
