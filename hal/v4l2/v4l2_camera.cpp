// v4l2_camera.cpp
#include "hal/v4l2/v4l2_camera.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>

#include <spdlog/spdlog.h>

#include "hal/v4l2/v4l2_device_list.h"
#include "hal/v4l2/v4l2_formats.h"

namespace vl::hal {

namespace {

int xioctl(int fd, unsigned long request, void* arg) {
    int r;
    do
        r = ::ioctl(fd, request, arg);
    while (r < 0 && errno == EINTR);
    return r;
}

} // namespace

Expected<std::unique_ptr<V4l2Camera>> V4l2Camera::open(const V4l2CameraOptions& options,
                                                       Clock& clock) {
    UniqueFd wake(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK));
    if (!wake)
        return Error::failed(options.key + ": eventfd: " + std::strerror(errno));
    if (options.pixelFormat != "auto" && v4l2FourccFromName(options.pixelFormat) == 0)
        return Error::badInput("camera.pixel_format \"" + options.pixelFormat +
                               "\": not a fourcc (GREY, Y16, YUYV, ...) or auto");
    auto cam = std::make_unique<V4l2Camera>(options, clock, std::move(wake));
    if (auto s = cam->openDevice(); !s)
        return s.error();
    return cam;
}

V4l2Camera::V4l2Camera(const V4l2CameraOptions& options, Clock& clock, UniqueFd wake)
    : options_(options)
    , clock_(clock)
    , wake_(std::move(wake)) {}

V4l2Camera::~V4l2Camera() {
    stop();
}

std::string V4l2Camera::where() const {
    return options_.key + " " + (path_.empty() ? "\"" + options_.device + "\"" : path_);
}

Error V4l2Camera::deviceError(const char* what, int err) const {
    if (err == ENODEV || err == ENXIO)
        return Error::failed(where() + ": the device is gone (" + std::strerror(err) + ")");
    return Error::failed(where() + ": " + what + ": " + std::strerror(err));
}

std::string V4l2Camera::describe() const {
    return "V4L2 " + path_ + " (" + name_ + ") " + std::to_string(options_.size.width) + "x" +
           std::to_string(options_.size.height) + " " + converter_.layout().name;
}

Status V4l2Camera::openDevice() {
    auto node = findV4l2Capture(options_.device, options_.index, options_.key);
    if (!node)
        return node.error();
    path_ = node->path;
    name_ = node->name.empty() ? node->card : node->name;
    fd_.reset(::open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
    if (!fd_)
        return Error::failed(where() + ": cannot open: " + std::strerror(errno));
    multiplanar_ = node->multiplanar;
    bufType_ = multiplanar_ ? V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE : V4L2_BUF_TYPE_VIDEO_CAPTURE;

    // The format: the configured one, else the best for gray among what the node offers.
    uint32_t fourcc = 0;
    if (options_.pixelFormat != "auto") {
        fourcc = v4l2FourccFromName(options_.pixelFormat);
        bool offered = false;
        for (const V4l2FormatInfo& f : node->formats)
            offered = offered || f.fourcc == fourcc;
        if (!offered || !v4l2Layout(fourcc, 64, 64, 0)) {
            std::string list;
            for (const V4l2FormatInfo& f : node->formats)
                if (f.convertible)
                    list += " " + v4l2FourccName(f.fourcc);
            return Error::badInput("camera.pixel_format \"" + options_.pixelFormat +
                                   "\": " + where() +
                                   (offered ? " offers it but veinlight cannot "
                                              "convert it"
                                            : " does not offer it") +
                                   " (usable:" + list + ")");
        }
    } else {
        int best = 1000;
        for (const V4l2FormatInfo& f : node->formats) {
            auto l = v4l2Layout(f.fourcc, 64, 64, 0);
            if (l && encodingPreference(l->encoding) < best) {
                best = encodingPreference(l->encoding);
                fourcc = f.fourcc;
            }
        }
    }

    v4l2_format fmt{};
    fmt.type = bufType_;
    uint32_t width = 0, height = 0, stride = 0;
    if (multiplanar_) {
        fmt.fmt.pix_mp.width = static_cast<uint32_t>(options_.size.width);
        fmt.fmt.pix_mp.height = static_cast<uint32_t>(options_.size.height);
        fmt.fmt.pix_mp.pixelformat = fourcc;
        fmt.fmt.pix_mp.field = V4L2_FIELD_NONE;
    } else {
        fmt.fmt.pix.width = static_cast<uint32_t>(options_.size.width);
        fmt.fmt.pix.height = static_cast<uint32_t>(options_.size.height);
        fmt.fmt.pix.pixelformat = fourcc;
        fmt.fmt.pix.field = V4L2_FIELD_NONE;
    }
    if (xioctl(fd_.get(), VIDIOC_S_FMT, &fmt) < 0)
        return deviceError("VIDIOC_S_FMT", errno);
    if (multiplanar_) {
        width = fmt.fmt.pix_mp.width;
        height = fmt.fmt.pix_mp.height;
        stride = fmt.fmt.pix_mp.plane_fmt[0].bytesperline;
        fourcc = fmt.fmt.pix_mp.pixelformat;
    } else {
        width = fmt.fmt.pix.width;
        height = fmt.fmt.pix.height;
        stride = fmt.fmt.pix.bytesperline;
        fourcc = fmt.fmt.pix.pixelformat;
    }
    if (static_cast<int>(width) != options_.size.width ||
        static_cast<int>(height) != options_.size.height) {
        std::string sizes;
        for (const V4l2NodeInfo& n : listV4l2Captures(true))
            if (n.path == path_)
                for (const V4l2FormatInfo& f : n.formats)
                    if (f.fourcc == fourcc)
                        for (const std::string& s : f.sizes)
                            sizes += " " + s;
        return Error::badInput("camera.width/height " + std::to_string(options_.size.width) + "x" +
                               std::to_string(options_.size.height) + ": " + where() + " gives " +
                               std::to_string(width) + "x" + std::to_string(height) + " in " +
                               v4l2FourccName(fourcc) +
                               " (sizes:" + (sizes.empty() ? " unknown" : sizes) + ")");
    }
    auto layout = v4l2Layout(fourcc, options_.size.width, options_.size.height, stride);
    if (!layout)
        return Error::failed(where() + ": the driver chose " + v4l2FourccName(fourcc) +
                             ", which veinlight cannot convert");
    if (auto s = converter_.configure(*layout); !s)
        return s.error().in(where());
    findControls();
    return {};
}

void V4l2Camera::findControls() {
    controls_ = {};
    auto query = [this](uint32_t id, v4l2_queryctrl& q) {
        q = {};
        q.id = id;
        return xioctl(fd_.get(), VIDIOC_QUERYCTRL, &q) == 0 && !(q.flags & V4L2_CTRL_FLAG_DISABLED);
    };
    v4l2_queryctrl q{};
    if (query(V4L2_CID_EXPOSURE_AUTO, q))
        controls_.exposureAuto = q.id;
    if (query(V4L2_CID_EXPOSURE_ABSOLUTE, q)) {
        controls_.exposureAbsolute = q.id;
        controls_.exposureMin = q.minimum;
        controls_.exposureMax = q.maximum;
    }
    if (query(V4L2_CID_AUTOGAIN, q))
        controls_.autogain = q.id;
    if (query(V4L2_CID_ANALOGUE_GAIN, q) || query(V4L2_CID_GAIN, q)) {
        controls_.gain = q.id;
        controls_.gainDefault = q.default_value;
        controls_.gainMin = q.minimum;
        controls_.gainMax = q.maximum;
    }
    if (loggedControls_)
        return;
    loggedControls_ = true;
    if (!controls_.exposureAbsolute)
        spdlog::info("{}: no exposure control; the sensor keeps its own exposure", where());
    if (!controls_.gain)
        spdlog::info("{}: no gain control; the sensor keeps its own gain", where());
}

Status V4l2Camera::applyExposure(const ExposureSettings& s) {
    exposure_ = s;
    if (!fd_)
        return {};
    auto set = [this](uint32_t id, int32_t value) -> Status {
        v4l2_control c{id, value};
        if (xioctl(fd_.get(), VIDIOC_S_CTRL, &c) < 0)
            return deviceError("VIDIOC_S_CTRL", errno);
        return {};
    };
    // Manual exposure and gain: automatic control would fight the LED timing.
    if (controls_.exposureAuto)
        (void)set(controls_.exposureAuto, V4L2_EXPOSURE_MANUAL);
    if (controls_.exposureAbsolute) {
        const auto units = static_cast<int32_t>(std::lround(s.exposureUs / 100.0)); // 100 us
        if (auto st = set(controls_.exposureAbsolute,
                          std::clamp(units, controls_.exposureMin, controls_.exposureMax));
            !st)
            return st;
    }
    if (controls_.autogain)
        (void)set(controls_.autogain, 0);
    if (controls_.gain) {
        // V4L2 gain units are the driver's own; its default is unity on the sensors we know
        // of, so the configured gain scales the default.
        const auto v = static_cast<int32_t>(std::lround(controls_.gainDefault * s.gain));
        if (auto st = set(controls_.gain, std::clamp(v, controls_.gainMin, controls_.gainMax)); !st)
            return st;
    }
    return {};
}

Status V4l2Camera::setExposure(const ExposureSettings& settings) {
    return applyExposure(settings);
}

Status V4l2Camera::startStreaming() {
    // Frame interval, where the driver lets us choose it.
    v4l2_streamparm parm{};
    parm.type = bufType_;
    if (xioctl(fd_.get(), VIDIOC_G_PARM, &parm) == 0 &&
        (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) && exposure_.frameRate > 0) {
        parm.parm.capture.timeperframe.numerator = 1000;
        parm.parm.capture.timeperframe.denominator =
            static_cast<uint32_t>(std::lround(exposure_.frameRate * 1000.0));
        (void)xioctl(fd_.get(), VIDIOC_S_PARM, &parm);
    }

    v4l2_requestbuffers req{};
    req.count = static_cast<uint32_t>(options_.bufferCount);
    req.type = bufType_;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_.get(), VIDIOC_REQBUFS, &req) < 0)
        return deviceError("VIDIOC_REQBUFS", errno);
    if (req.count < 2)
        return Error::failed(where() + ": the driver gave " + std::to_string(req.count) +
                             " buffer(s), streaming needs 2");
    buffers_.clear();
    buffers_.reserve(req.count);
    for (uint32_t i = 0; i < req.count; ++i) {
        v4l2_buffer b{};
        v4l2_plane planes[VIDEO_MAX_PLANES]{};
        b.type = bufType_;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = i;
        if (multiplanar_) {
            b.m.planes = planes;
            b.length = VIDEO_MAX_PLANES;
        }
        if (xioctl(fd_.get(), VIDIOC_QUERYBUF, &b) < 0)
            return deviceError("VIDIOC_QUERYBUF", errno);
        // Only the first plane is mapped: it holds luma, or the whole single-plane image.
        const size_t length = multiplanar_ ? planes[0].length : b.length;
        const int64_t offset = multiplanar_ ? planes[0].m.mem_offset : b.m.offset;
        auto map = MemoryMap::map(fd_.get(), length, offset, PROT_READ,
                                  where() + " buffer " + std::to_string(i));
        if (!map)
            return map.error();
        buffers_.push_back({std::move(*map), 0});
    }
    for (uint32_t i = 0; i < req.count; ++i) {
        v4l2_buffer b{};
        v4l2_plane planes[VIDEO_MAX_PLANES]{};
        b.type = bufType_;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = i;
        if (multiplanar_) {
            b.m.planes = planes;
            b.length = VIDEO_MAX_PLANES;
        }
        if (xioctl(fd_.get(), VIDIOC_QBUF, &b) < 0)
            return deviceError("VIDIOC_QBUF", errno);
    }
    int type = static_cast<int>(bufType_);
    if (xioctl(fd_.get(), VIDIOC_STREAMON, &type) < 0) {
        if (errno == EPIPE)
            return Error::failed(where() + ": VIDIOC_STREAMON: the media pipeline's formats do "
                                           "not match (a media-controller device: set it up "
                                           "with media-ctl, or use camera.backend = "
                                           "\"libcamera\")");
        return deviceError("VIDIOC_STREAMON", errno);
    }
    streaming_ = true;
    return {};
}

Status V4l2Camera::start(const ExposureSettings& settings) {
    stop();
    if (!fd_) {
        if (auto s = openDevice(); !s) {
            closeDevice();
            return s;
        }
    }
    exposure_ = settings;
    if (auto s = applyExposure(settings); !s)
        spdlog::warn("{}", s.error().message);
    if (auto s = startStreaming(); !s) {
        closeDevice();
        return s;
    }
    // Drain a stale wake-up from an interrupt() that nobody saw.
    uint64_t v;
    while (::read(wake_.get(), &v, sizeof v) > 0) {
    }
    sessionBase_ = lastSequence_ + 1;
    firstFrame_ = true;
    triggers_.clear();
    return {};
}

void V4l2Camera::closeDevice() {
    if (fd_ && streaming_) {
        int type = static_cast<int>(bufType_);
        (void)xioctl(fd_.get(), VIDIOC_STREAMOFF, &type);
    }
    streaming_ = false;
    buffers_.clear(); // unmaps
    if (fd_) {
        v4l2_requestbuffers req{};
        req.type = bufType_;
        req.memory = V4L2_MEMORY_MMAP;
        (void)xioctl(fd_.get(), VIDIOC_REQBUFS, &req);
    }
    fd_.reset();
}

void V4l2Camera::stop() {
    // Closing the node (not just stopping the stream) lets a vanished device go, and start()
    // then finds it again wherever it reappears.
    closeDevice();
}

void V4l2Camera::trigger(uint64_t tag, int64_t timeNs) {
    if (options_.externalTrigger)
        triggers_.note(tag, timeNs);
}

void V4l2Camera::interrupt() {
    const uint64_t one = 1;
    (void)::write(wake_.get(), &one, sizeof one);
}

Expected<CaptureStatus> V4l2Camera::capture(FrameSlot& out, std::chrono::milliseconds timeout) {
    if (!streaming_)
        return Error::failed(where() + ": not started (the last start failed)");
    const int64_t deadline = clock_.nowNs() + timeout.count() * 1'000'000;
    for (;;) {
        pollfd fds[2] = {{fd_.get(), POLLIN, 0}, {wake_.get(), POLLIN, 0}};
        const int64_t left = deadline - clock_.nowNs();
        if (left <= 0)
            return CaptureStatus::Timeout;
        const int r = ::poll(fds, 2, static_cast<int>((left + 999'999) / 1'000'000));
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0)
            return deviceError("poll", errno);
        if (r == 0)
            return CaptureStatus::Timeout;
        if (fds[1].revents & POLLIN) {
            uint64_t v;
            (void)::read(wake_.get(), &v, sizeof v);
            return CaptureStatus::Interrupted;
        }
        if (fds[0].revents & (POLLERR | POLLHUP | POLLNVAL)) {
            // vb2 reports POLLERR also for a queue with no buffer queued; ours always has
            // some, so this is the device going away.
            v4l2_capability probe{};
            return deviceError("poll",
                               xioctl(fd_.get(), VIDIOC_QUERYCAP, &probe) < 0 ? errno : EIO);
        }
        if (!(fds[0].revents & POLLIN))
            continue;

        v4l2_buffer b{};
        v4l2_plane planes[VIDEO_MAX_PLANES]{};
        b.type = bufType_;
        b.memory = V4L2_MEMORY_MMAP;
        if (multiplanar_) {
            b.m.planes = planes;
            b.length = VIDEO_MAX_PLANES;
        }
        if (xioctl(fd_.get(), VIDIOC_DQBUF, &b) < 0) {
            if (errno == EAGAIN)
                continue;
            return deviceError("VIDIOC_DQBUF", errno);
        }
        const int64_t now = clock_.nowNs();
        Status converted;
        const bool corrupt = b.flags & V4L2_BUF_FLAG_ERROR;
        if (!corrupt && b.index < buffers_.size()) {
            const Buffer& buf = buffers_[b.index];
            size_t used = multiplanar_ ? planes[0].bytesused - planes[0].data_offset : b.bytesused;
            const size_t start = multiplanar_ ? planes[0].data_offset : 0;
            if (used == 0) // some drivers leave bytesused 0; the whole buffer is the frame
                used = buf.map.length() - start;
            converted = converter_.convert(buf.map.data() + start, used, out.image);
        }
        if (xioctl(fd_.get(), VIDIOC_QBUF, &b) < 0)
            return deviceError("VIDIOC_QBUF", errno);
        if (corrupt)
            continue; // the driver flagged this frame as damaged; wait for the next
        if (!converted)
            return converted.error().in(where());

        if (firstFrame_) {
            driverFirst_ = b.sequence;
            firstFrame_ = false;
        }
        out.meta.sequence = sessionBase_ + static_cast<uint32_t>(b.sequence - driverFirst_);
        if (out.meta.sequence <= lastSequence_)
            out.meta.sequence = lastSequence_ + 1;
        lastSequence_ = out.meta.sequence;

        int64_t ts = static_cast<int64_t>(b.timestamp.tv_sec) * 1'000'000'000 +
                     static_cast<int64_t>(b.timestamp.tv_usec) * 1000;
        if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) != V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
            if (!loggedTimestamp_)
                spdlog::warn("{}: the driver's timestamps are not CLOCK_MONOTONIC (flags {:#x}); "
                             "frames are stamped when dequeued",
                             where(), b.flags);
            loggedTimestamp_ = true;
            ts = now;
        } else if (ts <= 0) {
            ts = now; // vivid stamps its first frame 0
        } else {
            // Some drivers stamp the frame's nominal end, which can be a little ahead of us.
            ts = std::min(ts, now);
            if ((b.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_EOF) {
                // Stamped at the end of the frame: the exposure started (at least) one
                // exposure time earlier. The readout time is unknown here and not subtracted.
                ts -= int64_t{exposure_.exposureUs} * 1000;
            }
        }
        out.meta.timestampNs = ts;
        out.meta.exposureUs = exposure_.exposureUs;
        out.meta.gain = static_cast<float>(exposure_.gain);
        out.meta.triggerTag = options_.externalTrigger ? triggers_.tagFor(ts) : 0;
        return CaptureStatus::Frame;
    }
}

} // namespace vl::hal
