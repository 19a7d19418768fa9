// kms_display.cpp
#include "hal/drm/kms_display.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <poll.h>

#include <drm_fourcc.h>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

namespace vl::hal {

namespace {

constexpr int64_t kConnectorCheckNs = 100 * kNsPerMs;
constexpr int64_t kRecoverEveryNs = 500 * kNsPerMs;

template <class T, void (*Free)(T*)>
struct DrmFree {
    void operator()(T* p) const { Free(p); }
};
using ResPtr = std::unique_ptr<drmModeRes, DrmFree<drmModeRes, drmModeFreeResources>>;
using ConnectorPtr =
    std::unique_ptr<drmModeConnector, DrmFree<drmModeConnector, drmModeFreeConnector>>;
using EncoderPtr = std::unique_ptr<drmModeEncoder, DrmFree<drmModeEncoder, drmModeFreeEncoder>>;
using PlaneResPtr =
    std::unique_ptr<drmModePlaneRes, DrmFree<drmModePlaneRes, drmModeFreePlaneResources>>;
using PlanePtr = std::unique_ptr<drmModePlane, DrmFree<drmModePlane, drmModeFreePlane>>;
using PropsPtr = std::unique_ptr<drmModeObjectProperties,
                                 DrmFree<drmModeObjectProperties, drmModeFreeObjectProperties>>;
using PropPtr =
    std::unique_ptr<drmModePropertyRes, DrmFree<drmModePropertyRes, drmModeFreeProperty>>;

// The id of property `name` of a KMS object (0 if it has none), and optionally its value.
uint32_t propertyId(int fd, uint32_t object, uint32_t type, const char* name,
                    uint64_t* value = nullptr) {
    PropsPtr props(drmModeObjectGetProperties(fd, object, type));
    if (!props)
        return 0;
    for (uint32_t i = 0; i < props->count_props; ++i) {
        PropPtr p(drmModeGetProperty(fd, props->props[i]));
        if (p && std::strcmp(p->name, name) == 0) {
            if (value)
                *value = props->prop_values[i];
            return p->prop_id;
        }
    }
    return 0;
}

DrmConnectorInfo connectorInfo(const drmModeConnector& c) {
    DrmConnectorInfo info;
    info.id = c.connector_id;
    info.name = drmConnectorName(c.connector_type, c.connector_type_id);
    info.connected = c.connection == DRM_MODE_CONNECTED;
    for (int m = 0; m < c.count_modes; ++m)
        info.modes.push_back({c.modes[m], (c.modes[m].type & DRM_MODE_TYPE_PREFERRED) != 0});
    return info;
}

bool deviceGoneError(int err) {
    return err == ENODEV || err == ENXIO || err == EIO;
}

} // namespace

Expected<std::unique_ptr<KmsDisplay>> KmsDisplay::open(const KmsOptions& options, Clock& clock) {
    if (options.api != "auto" && options.api != "atomic" && options.api != "legacy")
        return Error::badInput("display.kms_api \"" + options.api + "\": auto, atomic or legacy");
    auto d = std::make_unique<KmsDisplay>(options, clock);
    if (auto s = d->setUp(true); !s)
        return s.error();
    return d;
}

KmsDisplay::KmsDisplay(const KmsOptions& options, Clock& clock)
    : options_(options)
    , clock_(clock) {}

KmsDisplay::~KmsDisplay() {
    tearDown();
}

std::string KmsDisplay::describe() const {
    return "kms " + cardPath_ + " (" + driver_ + ") " + connectorName_ + " " + mode_.text() +
           (atomic_ ? " atomic" : " legacy");
}

Status KmsDisplay::openCard() {
    std::vector<std::string> candidates;
    if (options_.card == "auto") {
        for (const DrmCardInfo& c : listDrmCards()) {
            if (!c.kms)
                continue;
            for (const DrmConnectorInfo& k : c.connectors)
                if (options_.connector == "auto" ? k.connected : k.name == options_.connector) {
                    candidates.push_back(c.path);
                    break;
                }
        }
        if (candidates.empty())
            return Error::failed("display.card auto: no card that can do KMS has " +
                                 (options_.connector == "auto"
                                      ? std::string("a connected projector")
                                      : "connector " + options_.connector) +
                                 " (" + drmCardSummary(listDrmCards()) + ")");
    } else {
        candidates.push_back(options_.card);
    }
    const std::string& path = candidates.front();
    fd_.reset(::open(path.c_str(), O_RDWR | O_CLOEXEC | O_NONBLOCK));
    if (!fd_)
        return Error::failed("display.card \"" + path + "\": cannot open: " + std::strerror(errno) +
                             " (" + drmCardSummary(listDrmCards()) + ")");
    cardPath_ = path;
    if (drmVersionPtr v = drmGetVersion(fd_.get())) {
        driver_ = std::string(v->name, static_cast<size_t>(v->name_len));
        drmFreeVersion(v);
    }
    // Only the DRM master may set modes; the first opener is master unless a desktop or a
    // console compositor already is.
    if (!drmIsMaster(fd_.get()) && drmSetMaster(fd_.get()) != 0)
        return Error::failed("display.card " + path +
                             ": another program is DRM master of this card (a desktop or a "
                             "splash screen); veinlightd must own the projector");
    uint64_t cap = 0;
    if (drmGetCap(fd_.get(), DRM_CAP_DUMB_BUFFER, &cap) != 0 || !cap)
        return Error::failed("display.card " + path + " (" + driver_ +
                             "): no dumb buffers, not a display controller");
    if (drmGetCap(fd_.get(), DRM_CAP_TIMESTAMP_MONOTONIC, &cap) != 0 || !cap)
        spdlog::warn("display.card {}: vblank times are not CLOCK_MONOTONIC; the "
                     "capture-to-display latency will be wrong",
                     path);
    if (drmSetClientCap(fd_.get(), DRM_CLIENT_CAP_UNIVERSAL_PLANES, 1) != 0)
        return Error::failed("display.card " + path + ": no universal planes");
    atomic_ = false;
    if (options_.api != "legacy") {
        atomic_ = drmSetClientCap(fd_.get(), DRM_CLIENT_CAP_ATOMIC, 1) == 0;
        if (!atomic_ && options_.api == "atomic")
            return Error::badInput("display.kms_api atomic: " + path + " (" + driver_ +
                                   ") does not offer atomic modesetting");
    }
    return {};
}

Status KmsDisplay::pickOutput(bool first) {
    ResPtr res(drmModeGetResources(fd_.get()));
    if (!res)
        return Error::failed("display.card " + cardPath_ + ": " + std::strerror(errno));
    ConnectorPtr chosen;
    std::string names;
    for (int i = 0; i < res->count_connectors; ++i) {
        // A full probe (drmModeGetConnector): fresh modes after a hot-plug.
        ConnectorPtr c(drmModeGetConnector(fd_.get(), res->connectors[i]));
        if (!c)
            continue;
        const std::string name = drmConnectorName(c->connector_type, c->connector_type_id);
        const bool connected = c->connection == DRM_MODE_CONNECTED;
        names += (names.empty() ? "" : ", ") + name + (connected ? " connected" : " disconnected");
        const bool match = options_.connector == "auto" ? connected : name == options_.connector;
        if (match && !chosen)
            chosen = std::move(c);
    }
    if (!chosen)
        return Error::failed(
            "display.connector " + options_.connector + ": " +
            (options_.connector == "auto" ? "no connected connector" : "no such connector") +
            " on " + cardPath_ + " (" + names + ")");
    const DrmConnectorInfo info = connectorInfo(*chosen);
    if (!info.connected)
        return Error::failed("display.connector " + info.name + " on " + cardPath_ +
                             ": nothing connected (is the projector plugged in and on?)");
    Expected<DrmModeInfo> mode = pickDrmMode(info, options_.mode);
    if (!mode)
        return mode.error();
    if (!first && (mode->width() != size_.width || mode->height() != size_.height)) {
        // The runtime's frames were sized for the first mode; take that size again if offered.
        bool found = false;
        for (const DrmModeInfo& m : info.modes)
            if (m.width() == size_.width && m.height() == size_.height) {
                mode = m;
                found = true;
                break;
            }
        if (!found)
            return Error::failed("display.connector " + info.name +
                                 ": the projector came back "
                                 "without a " +
                                 std::to_string(size_.width) + "x" + std::to_string(size_.height) +
                                 " mode; restart veinlightd for the new size");
    }
    connectorId_ = info.id;
    connectorName_ = info.name;
    mode_ = *mode;

    // A CRTC: the one the connector drives now, else the first its encoders can use.
    crtcId_ = 0;
    if (chosen->encoder_id) {
        EncoderPtr e(drmModeGetEncoder(fd_.get(), chosen->encoder_id));
        if (e && e->crtc_id)
            crtcId_ = e->crtc_id;
    }
    for (int i = 0; !crtcId_ && i < chosen->count_encoders; ++i) {
        EncoderPtr e(drmModeGetEncoder(fd_.get(), chosen->encoders[i]));
        for (int k = 0; e && !crtcId_ && k < res->count_crtcs; ++k)
            if (e->possible_crtcs & (1u << k))
                crtcId_ = res->crtcs[k];
    }
    if (!crtcId_)
        return Error::failed("display.connector " + connectorName_ + ": no CRTC can drive it");
    for (int k = 0; k < res->count_crtcs; ++k)
        if (res->crtcs[k] == crtcId_)
            crtcIndex_ = k;
    return {};
}

Status KmsDisplay::findPlane() {
    planeId_ = 0;
    PlaneResPtr planes(drmModeGetPlaneResources(fd_.get()));
    for (uint32_t i = 0; planes && i < planes->count_planes; ++i) {
        PlanePtr p(drmModeGetPlane(fd_.get(), planes->planes[i]));
        if (!p || !(p->possible_crtcs & (1u << crtcIndex_)))
            continue;
        uint64_t type = 0;
        if (!propertyId(fd_.get(), p->plane_id, DRM_MODE_OBJECT_PLANE, "type", &type) ||
            type != DRM_PLANE_TYPE_PRIMARY)
            continue;
        bool xrgb = false;
        for (uint32_t f = 0; f < p->count_formats; ++f)
            xrgb = xrgb || p->formats[f] == DRM_FORMAT_XRGB8888;
        if (xrgb) {
            planeId_ = p->plane_id;
            break;
        }
    }
    if (!planeId_)
        return Error::failed("display.connector " + connectorName_ +
                             ": no primary plane with XRGB8888 for its CRTC");
    const int fd = fd_.get();
    props_.connCrtcId = propertyId(fd, connectorId_, DRM_MODE_OBJECT_CONNECTOR, "CRTC_ID");
    props_.crtcModeId = propertyId(fd, crtcId_, DRM_MODE_OBJECT_CRTC, "MODE_ID");
    props_.crtcActive = propertyId(fd, crtcId_, DRM_MODE_OBJECT_CRTC, "ACTIVE");
    props_.fbId = propertyId(fd, planeId_, DRM_MODE_OBJECT_PLANE, "FB_ID");
    props_.crtcId = propertyId(fd, planeId_, DRM_MODE_OBJECT_PLANE, "CRTC_ID");
    props_.srcX = propertyId(fd, planeId_, DRM_MODE_OBJECT_PLANE, "SRC_X");
    props_.srcY = propertyId(fd, planeId_, DRM_MODE_OBJECT_PLANE, "SRC_Y");
    props_.srcW = propertyId(fd, planeId_, DRM_MODE_OBJECT_PLANE, "SRC_W");
    props_.srcH = propertyId(fd, planeId_, DRM_MODE_OBJECT_PLANE, "SRC_H");
    props_.crtcX = propertyId(fd, planeId_, DRM_MODE_OBJECT_PLANE, "CRTC_X");
    props_.crtcY = propertyId(fd, planeId_, DRM_MODE_OBJECT_PLANE, "CRTC_Y");
    props_.crtcW = propertyId(fd, planeId_, DRM_MODE_OBJECT_PLANE, "CRTC_W");
    props_.crtcH = propertyId(fd, planeId_, DRM_MODE_OBJECT_PLANE, "CRTC_H");
    const Props& p = props_;
    if (atomic_ && (!p.connCrtcId || !p.crtcModeId || !p.crtcActive || !p.fbId || !p.crtcId ||
                    !p.srcW || !p.srcH || !p.crtcW || !p.crtcH)) {
        if (options_.api == "atomic")
            return Error::failed("display.kms_api atomic: " + driver_ + " lacks atomic properties");
        spdlog::warn("display: {} lacks atomic properties, using legacy modesetting", driver_);
        atomic_ = false;
        drmSetClientCap(fd, DRM_CLIENT_CAP_ATOMIC, 0);
    }
    return {};
}

Status KmsDisplay::setUp(bool first) {
    if (!fd_)
        if (auto s = openCard(); !s) {
            fd_.reset();
            return s;
        }
    if (auto s = pickOutput(first); !s)
        return s;
    if (auto s = findPlane(); !s)
        return s;
    if (first) {
        size_ = {mode_.width(), mode_.height()};
        refreshHz_ = mode_.refreshHz();
        periodNs_ = static_cast<int64_t>(1e9 / refreshHz_);
    }
    if (!buffers_[0]) {
        for (auto& b : buffers_) {
            auto buf = DumbBuffer::create(fd_.get(), size_.width, size_.height);
            if (!buf)
                return buf.error().in("display.card " + cardPath_);
            b = std::move(*buf);
        }
    }
    needModeset_ = true;
    return modeset();
}

Status KmsDisplay::modeset() {
    const uint32_t fb = buffers_[0]->framebuffer();
    if (atomic_) {
        if (modeBlob_)
            drmModeDestroyPropertyBlob(fd_.get(), modeBlob_);
        modeBlob_ = 0;
        if (drmModeCreatePropertyBlob(fd_.get(), &mode_.mode, sizeof mode_.mode, &modeBlob_) != 0)
            return Error::failed("display: cannot make the mode blob: " +
                                 std::string(std::strerror(errno)));
        AtomicRequest& r = request_;
        r.clear();
        r.add(connectorId_, props_.connCrtcId, crtcId_);
        r.add(crtcId_, props_.crtcModeId, modeBlob_);
        r.add(crtcId_, props_.crtcActive, 1);
        r.add(planeId_, props_.fbId, fb);
        r.add(planeId_, props_.crtcId, crtcId_);
        r.add(planeId_, props_.srcX, 0);
        r.add(planeId_, props_.srcY, 0);
        r.add(planeId_, props_.srcW, static_cast<uint64_t>(size_.width) << 16);
        r.add(planeId_, props_.srcH, static_cast<uint64_t>(size_.height) << 16);
        r.add(planeId_, props_.crtcX, 0);
        r.add(planeId_, props_.crtcY, 0);
        r.add(planeId_, props_.crtcW, static_cast<uint64_t>(size_.width));
        r.add(planeId_, props_.crtcH, static_cast<uint64_t>(size_.height));
        // Ask the driver first, so that a mode it cannot do fails here and not halfway.
        int err =
            r.commit(fd_.get(), DRM_MODE_ATOMIC_TEST_ONLY | DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
        if (err == 0)
            err = r.commit(fd_.get(), DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
        if (err != 0) {
            if (options_.api == "atomic" || deviceGoneError(-err))
                return Error::failed("display.mode " + mode_.text() + " on " + connectorName_ +
                                     ": the atomic modeset failed: " + std::strerror(-err));
            spdlog::warn("display: atomic modeset of {} on {} failed ({}), trying legacy",
                         mode_.text(), connectorName_, std::strerror(-err));
            atomic_ = false;
            drmSetClientCap(fd_.get(), DRM_CLIENT_CAP_ATOMIC, 0);
        }
    }
    if (!atomic_) {
        uint32_t conn = connectorId_;
        if (drmModeSetCrtc(fd_.get(), crtcId_, fb, 0, 0, &conn, 1, &mode_.mode) != 0)
            return Error::failed("display.mode " + mode_.text() + " on " + connectorName_ +
                                 ": drmModeSetCrtc failed: " + std::strerror(errno));
    }
    needModeset_ = false;
    return {};
}

void KmsDisplay::disableOutput() {
    if (!fd_ || needModeset_)
        return;
    if (atomic_) {
        AtomicRequest& r = request_;
        r.clear();
        r.add(connectorId_, props_.connCrtcId, 0);
        r.add(crtcId_, props_.crtcModeId, 0);
        r.add(crtcId_, props_.crtcActive, 0);
        r.add(planeId_, props_.fbId, 0);
        r.add(planeId_, props_.crtcId, 0);
        (void)r.commit(fd_.get(), DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
    } else {
        drmModeSetCrtc(fd_.get(), crtcId_, 0, 0, 0, nullptr, 0, nullptr);
    }
}

void KmsDisplay::tearDown() {
    // The projector goes dark when the daemon lets go of it, rather than freezing on the
    // last overlay.
    disableOutput();
    for (auto& b : buffers_)
        b.reset();
    if (fd_ && modeBlob_)
        drmModeDestroyPropertyBlob(fd_.get(), modeBlob_);
    modeBlob_ = 0;
    if (fd_)
        drmDropMaster(fd_.get());
    fd_.reset();
    needModeset_ = true;
}

void KmsDisplay::onFlip(int, unsigned sequence, unsigned sec, unsigned usec, unsigned, void* self) {
    auto* d = static_cast<KmsDisplay*>(self);
    d->flipDone_ = true;
    d->lastFlip_.sequence = sequence;
    d->lastFlip_.vblankNs = static_cast<int64_t>(sec) * kNsPerS + static_cast<int64_t>(usec) * 1000;
}

Expected<FlipInfo> KmsDisplay::waitForFlip() {
    drmEventContext ctx{};
    ctx.version = 3;
    ctx.page_flip_handler2 = &KmsDisplay::onFlip;
    // Generous: a vblank later than this means the CRTC stopped, not a busy machine.
    const int64_t waitNs = std::max<int64_t>(500 * kNsPerMs, 10 * periodNs_);
    const int64_t deadline = clock_.nowNs() + waitNs;
    while (!flipDone_) {
        const int64_t left = deadline - clock_.nowNs();
        if (left <= 0) {
            needModeset_ = true; // whatever stopped the vblanks, a modeset restarts them
            return Error::failed("display " + connectorName_ + ": no vblank within " +
                                 std::to_string(waitNs / kNsPerMs) + " ms of a page flip");
        }
        pollfd pfd{fd_.get(), POLLIN, 0};
        const int r = ::poll(&pfd, 1, static_cast<int>((left + kNsPerMs - 1) / kNsPerMs));
        if (r < 0 && errno != EINTR)
            return Error::failed("display " + connectorName_ + ": poll: " + std::strerror(errno));
        if (r > 0 && drmHandleEvent(fd_.get(), &ctx) != 0 && errno != EAGAIN) {
            if (deviceGoneError(errno)) {
                lose(cardPath_ + " is gone");
                return unavailable();
            }
        }
    }
    return lastFlip_;
}

Expected<FlipInfo> KmsDisplay::flip(size_t buffer) {
    if (needModeset_)
        if (auto s = modeset(); !s) {
            lose(s.error().message);
            return unavailable();
        }
    const uint32_t fb = buffers_[buffer]->framebuffer();
    // An event of an earlier flip that came after its wait gave up must not be taken for
    // this flip's.
    drmEventContext drain{};
    drain.version = 3;
    drain.page_flip_handler2 = &KmsDisplay::onFlip;
    pollfd pending{fd_.get(), POLLIN, 0};
    if (::poll(&pending, 1, 0) > 0)
        (void)drmHandleEvent(fd_.get(), &drain);
    flipDone_ = false;
    int err = 0;
    if (atomic_) {
        request_.clear();
        request_.add(planeId_, props_.fbId, fb);
        err = request_.commit(fd_.get(), DRM_MODE_ATOMIC_NONBLOCK | DRM_MODE_PAGE_FLIP_EVENT, this);
    } else if (drmModePageFlip(fd_.get(), crtcId_, fb, DRM_MODE_PAGE_FLIP_EVENT, this) != 0) {
        err = -errno;
    }
    if (err != 0) {
        if (deviceGoneError(-err)) {
            lose(cardPath_ + " is gone (" + std::strerror(-err) + ")");
            return unavailable();
        }
        needModeset_ = true; // e.g. the CRTC was switched off behind our back
        pace();
        return Error::failed("display " + connectorName_ +
                             ": page flip failed: " + std::strerror(-err));
    }
    auto r = waitForFlip();
    lastReturnNs_ = clock_.nowNs();
    return r;
}

bool KmsDisplay::connectorConnected(bool& deviceGone) const {
    // DRM_IOCTL_MODE_GETCONNECTOR with room for one mode reads the state the kernel last saw,
    // without the probe it would run for an empty mode list: cheap, and no allocation.
    drm_mode_modeinfo one{};
    drm_mode_get_connector c{};
    c.connector_id = connectorId_;
    c.count_modes = 1;
    c.modes_ptr = reinterpret_cast<uintptr_t>(&one);
    deviceGone = false;
    if (drmIoctl(fd_.get(), DRM_IOCTL_MODE_GETCONNECTOR, &c) != 0) {
        deviceGone = deviceGoneError(errno) || errno == ENOENT;
        return false;
    }
    return c.connection == DRM_MODE_CONNECTED;
}

void KmsDisplay::lose(std::string why) {
    if (!lost_)
        spdlog::warn("display: {}", why);
    lost_ = true;
    lostWhy_ = std::move(why);
    needModeset_ = true;
    nextRecoverNs_ = clock_.nowNs() + kRecoverEveryNs;
}

void KmsDisplay::checkConnector(int64_t now) {
    if (now < nextCheckNs_)
        return;
    nextCheckNs_ = now + kConnectorCheckNs;
    bool gone = false;
    if (!connectorConnected(gone))
        lose(gone ? cardPath_ + " is gone"
                  : "the projector on " + connectorName_ + " (" + cardPath_ + ") is unplugged");
}

void KmsDisplay::tryRecover(int64_t now) {
    if (now < nextRecoverNs_)
        return;
    nextRecoverNs_ = now + kRecoverEveryNs;
    bool gone = false;
    if (fd_ && !connectorConnected(gone) && !gone)
        return; // still unplugged: nothing to do until it is back
    if (gone || !fd_) {
        // The card itself went: start from nothing (new fd, new buffers).
        for (auto& b : buffers_)
            b.reset();
        modeBlob_ = 0;
        fd_.reset();
    }
    if (auto s = setUp(false); !s) {
        lostWhy_ = s.error().message;
        return;
    }
    lost_ = false;
    spdlog::info("display: {} is back", describe());
}

void KmsDisplay::pace() {
    // While the projector is gone the caller keeps its refresh cadence: one call per period.
    const int64_t next = lastReturnNs_ + periodNs_;
    if (clock_.nowNs() < next)
        clock_.sleepUntil(next);
    lastReturnNs_ = clock_.nowNs();
}

Expected<FlipInfo> KmsDisplay::unavailable() {
    pace();
    return Error::failed("display: " + lostWhy_);
}

Expected<FlipInfo> KmsDisplay::show(const cv::Mat& frame) {
    if (frame.size() != size_ || frame.type() != CV_8UC3)
        return Error::failed("display: frame is " + std::to_string(frame.cols) + "x" +
                             std::to_string(frame.rows) + ", the mode is " +
                             std::to_string(size_.width) + "x" + std::to_string(size_.height));
    const int64_t now = clock_.nowNs();
    if (lost_)
        tryRecover(now);
    else
        checkConnector(now);
    if (lost_)
        return unavailable();
    const size_t b = nextContent_;
    nextContent_ = nextContent_ == 1 ? 2 : 1;
    // XRGB8888 is B, G, R, X in memory: BGR -> BGRA into the mapped buffer, which is not on
    // screen (the other content buffer or the black one is).
    cv::cvtColor(frame, buffers_[b]->pixels(), cv::COLOR_BGR2BGRA);
    return flip(b);
}

Expected<FlipInfo> KmsDisplay::blank() {
    const int64_t now = clock_.nowNs();
    if (lost_)
        tryRecover(now);
    else
        checkConnector(now);
    if (lost_)
        return unavailable();
    return flip(0);
}

} // namespace vl::hal
