// libcamera_manager.cpp
#include "hal/libcamera/libcamera_manager.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sys/stat.h>

#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/property_ids.h>
#include <libcamera/request.h>
#include <libcamera/stream.h>

namespace vl::hal {

namespace {
std::mutex instanceMutex;
std::weak_ptr<LibcameraManager> shared;
} // namespace

Expected<std::shared_ptr<LibcameraManager>> LibcameraManager::instance() {
    std::lock_guard lock(instanceMutex);
    if (auto m = shared.lock())
        return m;
    // libcamera logs every INFO line to stderr by default; keep warnings and errors unless
    // the user asked for more. Set before libcamera's logger first reads it.
    ::setenv("LIBCAMERA_LOG_LEVELS", "*:WARN", 0);
    auto m = std::make_shared<LibcameraManager>();
    {
        std::lock_guard l(m->mutex_);
        if (auto s = m->startLocked(); !s)
            return s.error();
    }
    shared = m;
    return m;
}

LibcameraManager::LibcameraManager() = default;

LibcameraManager::~LibcameraManager() {
    if (manager_)
        manager_->stop();
    // Abandoned cameras belong to camera-manager threads that are gone; destroying them posts
    // messages to those threads and crashes. They are let go with the process instead.
    if (!abandoned_.empty())
        (void)std::make_unique<std::vector<Abandoned>>(std::move(abandoned_)).release();
}

Status LibcameraManager::startLocked() {
    if (manager_) {
        manager_->stop();
        manager_.reset();
    }
    auto m = std::make_unique<libcamera::CameraManager>();
    if (const int r = m->start(); r < 0)
        return Error::failed(std::string("libcamera: the camera manager did not start: ") +
                             std::strerror(-r));
    manager_ = std::move(m);
    stale_ = false;
    return {};
}

std::string LibcameraManager::listingLocked() const {
    const auto cams = manager_->cameras();
    if (cams.empty())
        return "no libcamera camera here";
    std::string s = "libcamera cameras here:";
    for (const auto& c : cams)
        s += " \"" + c->id() + "\";";
    s.pop_back();
    return s;
}

Expected<std::shared_ptr<libcamera::Camera>>
LibcameraManager::acquire(const std::string& id, int index, const std::string& key) {
    std::lock_guard lock(mutex_);
    const std::string what = key + (id.empty() ? "" : " \"" + id + "\"");
    auto find = [&]() -> std::shared_ptr<libcamera::Camera> {
        if (!id.empty())
            return manager_->get(id);
        const auto cams = manager_->cameras();
        return index >= 0 && static_cast<size_t>(index) < cams.size()
                   ? cams[static_cast<size_t>(index)]
                   : nullptr;
    };
    if (stale_ && held_ == 0)
        if (auto s = startLocked(); !s)
            return s.error().in(what);
    std::shared_ptr<libcamera::Camera> cam = find();
    if (!cam && held_ == 0) {
        // Perhaps it appeared after the manager started and no udev told libcamera.
        if (auto s = startLocked(); !s)
            return s.error().in(what);
        cam = find();
    }
    if (!cam) {
        if (id.empty())
            return Error::failed(what + ": empty, so the " + (index == 0 ? "first" : "second") +
                                 " libcamera camera is meant, but there " +
                                 (manager_->cameras().size() == 1
                                      ? "is only one"
                                      : "are " + std::to_string(manager_->cameras().size())) +
                                 " (" + listingLocked() + ")");
        return Error::failed(what + ": no such libcamera camera (" + listingLocked() + ")");
    }
    if (const int r = cam->acquire(); r < 0) {
        if (r == -ENODEV)
            stale_ = true;
        return Error::failed(
            what + ": cannot acquire \"" + cam->id() +
            "\": " + (r == -EBUSY ? std::string("in use by another program") : std::strerror(-r)));
    }
    ++held_;
    return cam;
}

void LibcameraManager::release(std::shared_ptr<libcamera::Camera>& camera) {
    if (!camera)
        return;
    camera->release();
    camera.reset();
    std::lock_guard lock(mutex_);
    --held_;
}

LibcameraManager::Abandoned::Abandoned() = default;
LibcameraManager::Abandoned::Abandoned(Abandoned&&) noexcept = default;
LibcameraManager::Abandoned::~Abandoned() = default;

void LibcameraManager::abandon(Abandoned remains) {
    std::lock_guard lock(mutex_);
    abandoned_.push_back(std::move(remains));
    --held_;
    stale_ = true;
}

std::vector<std::string>
LibcameraManager::videoNodes(const std::shared_ptr<libcamera::Camera>& camera) {
    std::vector<std::string> out;
    std::lock_guard lock(mutex_);
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/dev", ec)) {
        const std::string name = e.path().filename().string();
        struct stat st {};
        if (name.rfind("video", 0) != 0 || ::stat(e.path().c_str(), &st) != 0 ||
            !S_ISCHR(st.st_mode))
            continue;
        if (manager_->get(st.st_rdev) == camera)
            out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());
    return out;
}

void LibcameraManager::markStale() {
    std::lock_guard lock(mutex_);
    stale_ = true;
}

std::vector<LibcameraCameraInfo> LibcameraManager::cameras(bool streams) {
    std::lock_guard lock(mutex_);
    if (stale_ && held_ == 0)
        (void)startLocked();
    std::vector<LibcameraCameraInfo> out;
    if (!manager_)
        return out;
    for (const auto& c : manager_->cameras()) {
        LibcameraCameraInfo info;
        info.id = c->id();
        if (auto model = c->properties().get(libcamera::properties::Model))
            info.model = *model;
        for (const auto& [role, name] :
             {std::pair{libcamera::StreamRole::Raw, "raw"},
              std::pair{libcamera::StreamRole::VideoRecording, "video"}}) {
            if (!streams)
                break;
            auto config = c->generateConfiguration({role});
            if (!config || config->empty())
                continue;
            const libcamera::StreamFormats& formats = config->at(0).formats();
            std::string line = name + std::string(":");
            for (const libcamera::PixelFormat& f : formats.pixelformats())
                line += " " + f.toString() + " " + formats.range(f).toString();
            info.streams.push_back(line);
        }
        out.push_back(std::move(info));
    }
    return out;
}

} // namespace vl::hal
