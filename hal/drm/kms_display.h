// kms_display.h - the projector on DRM/KMS (display.backend = "kms"), straight to scan-out.
//
// Set-up: the card (display.card, or the first card that can do KMS and has the connector),
// DRM master (no desktop may own the projector), the connector (display.connector, or the
// first connected one), the mode (display.mode, or the preferred one), a CRTC and its primary
// plane, and three dumb buffers (XRGB8888) mapped once: one stays black, two take frames in
// turn. The mode is set by an atomic commit, tried first with TEST_ONLY, where the driver
// offers atomic (display.kms_api = "auto"/"atomic"), else by the legacy SetCrtc.
//
// Each show()/blank() is one non-blocking page flip with an event (an atomic commit of the
// plane's FB_ID, or the legacy PageFlip) and waits for that event: it returns at the vblank
// the frame went on screen with that vblank's sequence and CLOCK_MONOTONIC time, which the
// runtime uses for the capture-to-display latency. Nothing is allocated per flip (the atomic
// commit is built in fixed arrays, see atomic_request.h).
//
// Unplugging: the connector's state is read (without a probe) every 100 ms; when the
// projector is unplugged (or the card vanishes), show() and blank() return an error that
// names the connector, paced at the refresh period, and every 500 ms the display looks
// again; when the projector is back it is modeset anew (same size: the runtime's frames are
// sized once) and flips resume by themselves.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "hal/core/clock.h"
#include "hal/core/display.h"
#include "hal/core/unique_fd.h"
#include "hal/drm/atomic_request.h"
#include "hal/drm/drm_card_list.h"
#include "hal/drm/dumb_buffer.h"

namespace vl::hal {

struct KmsOptions {
    std::string card = "auto";      // /dev/dri/cardN or auto
    std::string connector = "auto"; // HDMI-A-1 or auto (the first connected)
    std::string mode = "auto";      // WxH, WxH@HZ or auto (the preferred mode)
    std::string api = "auto";       // auto (atomic where offered), atomic, legacy
};

class KmsDisplay final : public Display {
public:
    // Errors name the key (display.card, display.connector, display.mode) and list what the
    // machine has.
    static Expected<std::unique_ptr<KmsDisplay>> open(const KmsOptions& options, Clock& clock);
    ~KmsDisplay() override;
    KmsDisplay(const KmsDisplay&) = delete;
    KmsDisplay& operator=(const KmsDisplay&) = delete;

    [[nodiscard]] std::string describe() const override;
    [[nodiscard]] cv::Size size() const override { return size_; }
    [[nodiscard]] double refreshHz() const override { return refreshHz_; }
    Expected<FlipInfo> show(const cv::Mat& frame) override;
    Expected<FlipInfo> blank() override;

    [[nodiscard]] bool atomic() const { return atomic_; }
    [[nodiscard]] bool present() const { return !lost_; }
    [[nodiscard]] const std::string& cardPath() const { return cardPath_; }
    [[nodiscard]] const std::string& connectorName() const { return connectorName_; }

    KmsDisplay(const KmsOptions& options, Clock& clock);

private:
    struct Props {
        uint32_t connCrtcId = 0;
        uint32_t crtcModeId = 0, crtcActive = 0;
        uint32_t fbId = 0, crtcId = 0;
        uint32_t srcX = 0, srcY = 0, srcW = 0, srcH = 0;
        uint32_t crtcX = 0, crtcY = 0, crtcW = 0, crtcH = 0;
    };

    Status setUp(bool first);
    Status openCard();
    Status pickOutput(bool first);
    Status findPlane();
    Status modeset();
    void disableOutput();
    void tearDown();
    Expected<FlipInfo> flip(size_t buffer);
    Expected<FlipInfo> waitForFlip();
    Expected<FlipInfo> unavailable();
    void lose(std::string why);
    void checkConnector(int64_t now);
    void tryRecover(int64_t now);
    [[nodiscard]] bool connectorConnected(bool& deviceGone) const;
    void pace();
    static void onFlip(int fd, unsigned sequence, unsigned sec, unsigned usec, unsigned crtc,
                       void* self);

    KmsOptions options_;
    Clock& clock_;
    UniqueFd fd_;
    std::string cardPath_, driver_, connectorName_;
    bool atomic_ = false;
    uint32_t connectorId_ = 0, crtcId_ = 0, planeId_ = 0;
    int crtcIndex_ = 0;
    DrmModeInfo mode_;
    cv::Size size_;
    double refreshHz_ = 60.0;
    int64_t periodNs_ = 16'666'667;
    uint32_t modeBlob_ = 0;
    Props props_;
    std::array<std::unique_ptr<DumbBuffer>, 3> buffers_; // [0] stays black
    size_t nextContent_ = 1;
    bool needModeset_ = true;
    AtomicRequest request_;

    bool lost_ = false;
    std::string lostWhy_;
    int64_t nextCheckNs_ = 0;
    int64_t nextRecoverNs_ = 0;
    int64_t lastReturnNs_ = 0;

    bool flipDone_ = false;
    FlipInfo lastFlip_;
};

} // namespace vl::hal
