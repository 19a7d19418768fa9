// png_display.h - a projector that writes what it shows to PNG files (display.backend = "png").
//
// Paced by a simulated vblank. Every Nth non-black frame is written as frame_NNNNNN.png, and
// the newest non-black frame is kept as last.png (rewritten with each written frame and at
// close). PNG encoding takes milliseconds, so it runs on a writer thread fed through a
// one-slot mailbox (newest wins); the output thread only copies the frame. Files are written
// atomically.
#pragma once

#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <thread>

#include "hal/core/display.h"
#include "hal/core/vblank_pacer.h"

namespace vl::hal {

class PngDisplay final : public Display {
public:
    static Expected<std::unique_ptr<PngDisplay>>
    open(Clock& clock, std::filesystem::path dir, cv::Size size, double refreshHz, int everyNth);
    ~PngDisplay() override;

    [[nodiscard]] std::string describe() const override;
    [[nodiscard]] cv::Size size() const override { return size_; }
    [[nodiscard]] double refreshHz() const override { return refreshHz_; }
    Expected<FlipInfo> show(const cv::Mat& frame) override;
    Expected<FlipInfo> blank() override;

    [[nodiscard]] uint64_t framesWritten() const;

    PngDisplay(Clock& clock, std::filesystem::path dir, cv::Size size, double refreshHz,
               int everyNth);

private:
    void writerLoop();

    std::filesystem::path dir_;
    cv::Size size_;
    double refreshHz_;
    int everyNth_;
    VblankPacer pacer_;
    uint64_t shown_ = 0; // non-black frames shown

    mutable std::mutex mutex_;
    std::condition_variable cv_;
    cv::Mat pending_; // frame handed to the writer
    uint64_t pendingIndex_ = 0;
    bool hasPending_ = false;
    bool stopping_ = false;
    cv::Mat last_; // newest non-black frame shown
    bool hasLast_ = false;
    uint64_t written_ = 0;
    std::thread writer_;
};

} // namespace vl::hal
