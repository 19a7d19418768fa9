// libcamera_camera.cpp
#include "hal/libcamera/libcamera_camera.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>

#include <libcamera/camera.h>
#include <libcamera/control_ids.h>
#include <libcamera/framebuffer.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/request.h>
#include <spdlog/spdlog.h>

#include "hal/libcamera/libcamera_formats.h"

namespace vl::hal {

namespace cid = libcamera::controls;

namespace {

// The format of `formats` that converts best, or the named one; invalid if none.
libcamera::PixelFormat bestFormat(const libcamera::StreamFormats& formats,
                                  const std::string& wanted, int& preference) {
    libcamera::PixelFormat best;
    preference = 1000;
    for (const libcamera::PixelFormat& f : formats.pixelformats()) {
        auto l = libcameraLayout(f, 64, 64, 0);
        if (!l)
            continue;
        if (wanted != "auto") {
            if (f.toString() == wanted) {
                preference = encodingPreference(l->encoding);
                return f;
            }
            continue;
        }
        if (encodingPreference(l->encoding) < preference) {
            preference = encodingPreference(l->encoding);
            best = f;
        }
    }
    return best;
}

std::string formatList(const libcamera::StreamFormats& formats) {
    std::string s;
    for (const libcamera::PixelFormat& f : formats.pixelformats())
        s += (s.empty() ? "" : " ") + f.toString();
    return s.empty() ? "none" : s;
}

} // namespace

Expected<std::unique_ptr<LibcameraCamera>>
LibcameraCamera::open(const LibcameraCameraOptions& options, Clock& clock) {
    auto manager = LibcameraManager::instance();
    if (!manager)
        return manager.error().in(options.key);
    auto cam = std::make_unique<LibcameraCamera>(options, clock, *manager);
    if (auto s = cam->acquireAndConfigure(); !s) {
        cam->release();
        return s.error();
    }
    return cam;
}

LibcameraCamera::LibcameraCamera(const LibcameraCameraOptions& options, Clock& clock,
                                 std::shared_ptr<LibcameraManager> manager)
    : options_(options)
    , clock_(clock)
    , manager_(std::move(manager)) {}

LibcameraCamera::~LibcameraCamera() {
    stop();
    release();
}

std::string LibcameraCamera::where() const {
    return options_.key + " \"" + (id_.empty() ? options_.id : id_) + "\"";
}

std::string LibcameraCamera::describe() const {
    return "libcamera \"" + id_ + "\" " + std::to_string(options_.size.width) + "x" +
           std::to_string(options_.size.height) + " " + converter_.layout().name;
}

std::string LibcameraCamera::controlsApplied() const {
    std::string s;
    if (hasExposure_)
        s += "ExposureTime ";
    if (hasGain_)
        s += "AnalogueGain ";
    if (hasFrameDuration_)
        s += "FrameDurationLimits ";
    if (!s.empty())
        s.pop_back();
    return s;
}

Status LibcameraCamera::acquireAndConfigure() {
    auto cam = manager_->acquire(options_.id, options_.index, options_.key);
    if (!cam)
        return cam.error();
    camera_ = *cam;
    id_ = camera_->id();
    disconnected_ = false;
    camera_->disconnected.connect(this, &LibcameraCamera::onDisconnected);

    // Raw first: a mono sensor gives its native R8/R10 there without an ISP in the way. A
    // colour or ISP pipeline gives YUV or RGB in the video role.
    libcamera::PixelFormat format;
    std::unique_ptr<libcamera::CameraConfiguration> config;
    int bestPreference = 1000;
    std::string offered;
    for (libcamera::StreamRole role :
         {libcamera::StreamRole::Raw, libcamera::StreamRole::VideoRecording}) {
        auto c = camera_->generateConfiguration({role});
        if (!c || c->empty())
            continue;
        int preference = 0;
        const libcamera::PixelFormat f =
            bestFormat(c->at(0).formats(), options_.pixelFormat, preference);
        offered += (offered.empty() ? "" : "; ") + formatList(c->at(0).formats());
        // A raw role is taken only for mono; for colour the ISP's output is better.
        const bool take = f.isValid() && preference < bestPreference &&
                          (role != libcamera::StreamRole::Raw || preference <= 2 ||
                           options_.pixelFormat != "auto");
        if (take) {
            bestPreference = preference;
            format = f;
            config = std::move(c);
        }
    }
    if (!config)
        return Error::failed(options_.pixelFormat == "auto"
                                 ? where() + ": offers no format veinlight can turn into gray (" +
                                       offered + ")"
                                 : "camera.pixel_format \"" + options_.pixelFormat +
                                       "\": " + where() + " does not offer it (" + offered + ")");
    libcamera::StreamConfiguration& sc = config->at(0);
    sc.pixelFormat = format;
    sc.size = libcamera::Size(static_cast<unsigned>(options_.size.width),
                              static_cast<unsigned>(options_.size.height));
    sc.bufferCount = static_cast<unsigned>(options_.bufferCount);
    const auto status = config->validate();
    if (status == libcamera::CameraConfiguration::Invalid)
        return Error::failed(where() + ": the configuration " + sc.toString() + " is invalid");
    if (sc.pixelFormat != format || sc.size.width != static_cast<unsigned>(options_.size.width) ||
        sc.size.height != static_cast<unsigned>(options_.size.height))
        return Error::badInput("camera.width/height " + std::to_string(options_.size.width) + "x" +
                               std::to_string(options_.size.height) + ": " + where() + " gives " +
                               sc.toString() + " (sizes for " + format.toString() + ": " +
                               sc.formats().range(format).toString() + ")");
    if (const int r = camera_->configure(config.get()); r < 0)
        return Error::failed(where() + ": configure " + sc.toString() + ": " + std::strerror(-r));
    auto layout =
        libcameraLayout(sc.pixelFormat, options_.size.width, options_.size.height, sc.stride);
    if (!layout)
        return Error::failed(where() + ": cannot convert " + sc.pixelFormat.toString());
    if (auto s = converter_.configure(*layout); !s)
        return s.error().in(where());
    stream_ = sc.stream();
    config_ = std::move(config);

    const std::vector<std::string> nodes = manager_->videoNodes(camera_);
    sentinelPath_ = nodes.empty() ? "" : nodes.front();
    sentinel_.reset(
        nodes.empty() ? -1 : ::open(sentinelPath_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));

    const libcamera::ControlInfoMap& ctrls = camera_->controls();
    hasExposure_ = ctrls.count(&cid::ExposureTime) > 0;
    hasGain_ = ctrls.count(&cid::AnalogueGain) > 0;
    hasFrameDuration_ = ctrls.count(&cid::FrameDurationLimits) > 0;
    hasAe_ = ctrls.count(&cid::AeEnable) > 0;
    return {};
}

bool LibcameraCamera::deviceGone() const {
    if (!sentinel_)
        return false;
    v4l2_capability cap{};
    return ::ioctl(sentinel_.get(), VIDIOC_QUERYCAP, &cap) < 0 && errno == ENODEV;
}

void LibcameraCamera::release() {
    sentinel_.reset();
    if (camera_) {
        camera_->disconnected.disconnect(this);
        config_.reset();
        stream_ = nullptr;
        manager_->release(camera_);
    }
}

void LibcameraCamera::onDisconnected() {
    // libcamera's thread (for UVC cameras, through udev): only note it and wake capture().
    disconnected_ = true;
    mailbox_.wake();
}

void LibcameraCamera::onRequestCompleted(libcamera::Request* r) {
    mailbox_.put(r);
}

void LibcameraCamera::applyControls(libcamera::ControlList& c) {
    // Manual exposure: automatic control would fight the LED timing and the scan patterns.
    if (hasAe_)
        c.set(cid::AeEnable, false);
    if (hasExposure_)
        c.set(cid::ExposureTime, static_cast<int32_t>(exposure_.exposureUs));
    if (hasGain_)
        c.set(cid::AnalogueGain, static_cast<float>(exposure_.gain));
    if (hasFrameDuration_ && exposure_.frameRate > 0) {
        const auto us = static_cast<int64_t>(std::llround(1e6 / exposure_.frameRate));
        c.set(cid::FrameDurationLimits, {us, us});
    }
}

Status LibcameraCamera::startStreaming() {
    allocator_ = std::make_unique<libcamera::FrameBufferAllocator>(camera_);
    if (const int r = allocator_->allocate(stream_); r < 0)
        return Error::failed(where() + ": cannot allocate buffers: " + std::strerror(-r));
    const auto& buffers = allocator_->buffers(stream_);
    if (buffers.size() > RequestMailbox::kCapacity)
        return Error::failed(where() + ": " + std::to_string(buffers.size()) +
                             " buffers, at most " + std::to_string(RequestMailbox::kCapacity));
    mapped_.clear();
    requests_.clear();
    for (size_t i = 0; i < buffers.size(); ++i) {
        libcamera::FrameBuffer* fb = buffers[i].get();
        const libcamera::FrameBuffer::Plane& p = fb->planes()[0];
        // The plane may sit at an offset in a dmabuf shared by all planes: map from the start
        // of the dmabuf to the end of the first plane.
        const size_t offset =
            p.offset == libcamera::FrameBuffer::Plane::kInvalidOffset ? 0 : p.offset;
        auto map = MemoryMap::map(p.fd.get(), offset + p.length, 0, PROT_READ,
                                  where() + " buffer " + std::to_string(i));
        if (!map)
            return map.error();
        Mapped m;
        m.plane = map->data() + offset;
        m.length = p.length;
        m.map = std::move(*map);
        mapped_.push_back(std::move(m));
        fb->setCookie(i);
        std::unique_ptr<libcamera::Request> req = camera_->createRequest(i);
        if (!req)
            return Error::failed(where() + ": cannot create a request");
        if (const int r = req->addBuffer(stream_, fb); r < 0)
            return Error::failed(where() +
                                 ": cannot add a buffer to a request: " + std::strerror(-r));
        requests_.push_back(std::move(req));
    }
    mailbox_.clear();
    camera_->requestCompleted.connect(this, &LibcameraCamera::onRequestCompleted);
    libcamera::ControlList startControls(cid::controls);
    applyControls(startControls);
    controlsPending_ = false;
    if (const int r = camera_->start(&startControls); r < 0) {
        camera_->requestCompleted.disconnect(this);
        return Error::failed(where() + ": start: " + std::strerror(-r));
    }
    running_ = true;
    for (auto& req : requests_)
        if (const int r = camera_->queueRequest(req.get()); r < 0)
            return Error::failed(where() + ": queueRequest: " + std::strerror(-r));
    return {};
}

Status LibcameraCamera::start(const ExposureSettings& settings) {
    stop();
    exposure_ = settings;
    if (!camera_) {
        if (auto s = acquireAndConfigure(); !s) {
            release();
            return s;
        }
    }
    if (auto s = startStreaming(); !s) {
        stop();
        release();
        manager_->markStale();
        return s;
    }
    sessionBase_ = lastSequence_ + 1;
    firstFrame_ = true;
    triggers_.clear();
    if (!loggedControls_ && (!hasExposure_ || !hasGain_))
        spdlog::info("{}: the camera takes {}; the rest stays at the sensor's own values", where(),
                     controlsApplied().empty() ? "no exposure control" : controlsApplied());
    loggedControls_ = true;
    return {};
}

void LibcameraCamera::stop() {
    if (running_ && !disconnected_ && deviceGone()) {
        // Stopping would abort the process (see the header); leave it to the manager.
        camera_->requestCompleted.disconnect(this);
        camera_->disconnected.disconnect(this);
        LibcameraManager::Abandoned remains;
        remains.camera = std::move(camera_);
        remains.allocator = std::move(allocator_);
        remains.requests = std::move(requests_);
        remains.config = std::move(config_);
        manager_->abandon(std::move(remains));
        spdlog::warn("{}: its device {} vanished while streaming; libcamera cannot stop it, so "
                     "it is left behind and the cameras are enumerated again",
                     where(), sentinelPath_);
        running_ = false;
        stream_ = nullptr;
        mailbox_.clear();
        mapped_.clear();
        sentinel_.reset();
        return;
    }
    if (running_) {
        camera_->stop(); // completes every queued request as cancelled, on libcamera's thread
        running_ = false;
    }
    if (camera_)
        camera_->requestCompleted.disconnect(this);
    mailbox_.clear();
    requests_.clear();
    mapped_.clear();
    if (allocator_ && stream_)
        allocator_->free(stream_);
    allocator_.reset();
    // Letting go of the camera lets a vanished one be found again (see libcamera_manager.h).
    if (disconnected_)
        manager_->markStale();
    release();
}

Status LibcameraCamera::setExposure(const ExposureSettings& settings) {
    exposure_ = settings;
    controlsPending_ = true; // applied with the next request queued
    return {};
}

void LibcameraCamera::requeue(libcamera::Request* r) {
    r->reuse(libcamera::Request::ReuseBuffers);
    if (controlsPending_) {
        applyControls(r->controls());
        controlsPending_ = false;
    }
    (void)camera_->queueRequest(r);
}

void LibcameraCamera::trigger(uint64_t tag, int64_t timeNs) {
    if (options_.externalTrigger)
        triggers_.note(tag, timeNs);
}

void LibcameraCamera::interrupt() {
    mailbox_.wake();
}

Expected<CaptureStatus> LibcameraCamera::capture(FrameSlot& out,
                                                 std::chrono::milliseconds timeout) {
    if (!running_)
        return Error::failed(where() + ": not started (the last start failed)");
    const int64_t deadline = clock_.nowNs() + timeout.count() * kNsPerMs;
    for (;;) {
        const int64_t left = deadline - clock_.nowNs();
        if (left <= 0)
            return CaptureStatus::Timeout;
        // Slices of at most 100 ms, so that a vanished device is noticed within that.
        RequestMailbox::Taken t = mailbox_.take(
            std::chrono::milliseconds(std::min<int64_t>((left + 999'999) / 1'000'000, 100)));
        if (t.count == 0 && !t.woken && deviceGone()) {
            manager_->markStale();
            return Error::failed(where() + ": the camera is gone (" + sentinelPath_ +
                                 " was unregistered)");
        }
        if (disconnected_) // the camera is gone: its requests are not queued again
            return Error::failed(where() + ": the camera is gone (libcamera: disconnected)");
        // The newest complete frame wins; older ones are queued again at once (counted).
        libcamera::Request* newest = nullptr;
        bool cancelled = false;
        for (size_t i = 0; i < t.count; ++i) {
            libcamera::Request* r = t.requests[i];
            const bool good = r->status() == libcamera::Request::RequestComplete &&
                              r->buffers().begin()->second->metadata().status ==
                                  libcamera::FrameMetadata::FrameSuccess;
            cancelled = cancelled || r->status() == libcamera::Request::RequestCancelled;
            if (good && newest) {
                ++skipped_;
                requeue(newest);
            }
            if (good)
                newest = r;
            else if (r->status() != libcamera::Request::RequestCancelled)
                requeue(r); // a damaged frame: try again with the buffer
        }
        if (cancelled && !newest) {
            // libcamera cancels what it cannot complete: the pipeline stopped under us.
            manager_->markStale();
            return Error::failed(where() + ": requests cancelled while running (the camera "
                                           "stopped delivering)");
        }
        if (!newest) {
            if (t.woken)
                return CaptureStatus::Interrupted;
            continue;
        }
        libcamera::FrameBuffer* fb = newest->buffers().begin()->second;
        const libcamera::FrameMetadata& md = fb->metadata();
        const Mapped& m = mapped_[fb->cookie()];
        size_t used = md.planes().empty() ? m.length : md.planes()[0].bytesused;
        if (used == 0 || used > m.length)
            used = m.length;
        const Status converted = converter_.convert(m.plane, used, out.image);

        if (firstFrame_) {
            driverFirst_ = md.sequence;
            firstFrame_ = false;
        }
        out.meta.sequence = sessionBase_ + static_cast<uint32_t>(md.sequence - driverFirst_);
        if (out.meta.sequence <= lastSequence_)
            out.meta.sequence = lastSequence_ + 1;
        lastSequence_ = out.meta.sequence;
        const libcamera::ControlList& meta = newest->metadata();
        const auto sensorTs = meta.get(cid::SensorTimestamp);
        out.meta.timestampNs = sensorTs ? *sensorTs : static_cast<int64_t>(md.timestamp);
        const auto exposure = meta.get(cid::ExposureTime);
        out.meta.exposureUs = exposure ? *exposure : exposure_.exposureUs;
        const auto gain = meta.get(cid::AnalogueGain);
        out.meta.gain = gain ? *gain : static_cast<float>(exposure_.gain);
        out.meta.triggerTag = options_.externalTrigger ? triggers_.tagFor(out.meta.timestampNs) : 0;
        requeue(newest);
        if (!converted)
            return converted.error().in(where());
        if (t.woken) // an interrupt that came with the frame: deliver, then report it
            mailbox_.wake();
        return CaptureStatus::Frame;
    }
}

} // namespace vl::hal
