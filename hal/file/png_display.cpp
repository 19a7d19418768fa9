// png_display.cpp
#include "hal/file/png_display.h"

#include <cstdio>

#include "hal/io/atomic_file.h"

namespace vl::hal {

Expected<std::unique_ptr<PngDisplay>> PngDisplay::open(Clock& clock, std::filesystem::path dir,
                                                       cv::Size size, double refreshHz,
                                                       int everyNth) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        return Error::failed("display.dir " + dir.string() +
                             ": cannot create directory: " + ec.message());
    return std::make_unique<PngDisplay>(clock, std::move(dir), size, refreshHz, everyNth);
}

PngDisplay::PngDisplay(Clock& clock, std::filesystem::path dir, cv::Size size, double refreshHz,
                       int everyNth)
    : dir_(std::move(dir))
    , size_(size)
    , refreshHz_(refreshHz)
    , everyNth_(everyNth)
    , pacer_(clock, refreshHz) {
    pending_.create(size_, CV_8UC3);
    last_.create(size_, CV_8UC3);
    writer_ = std::thread([this] { writerLoop(); });
}

PngDisplay::~PngDisplay() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    cv_.notify_all();
    writer_.join();
    // The last frame shown is always on disk when the display closes.
    if (hasLast_)
        (void)io::writePngAtomically(dir_ / "last.png", last_);
}

std::string PngDisplay::describe() const {
    return "png display " + std::to_string(size_.width) + "x" + std::to_string(size_.height) +
           " -> " + dir_.string();
}

Expected<FlipInfo> PngDisplay::show(const cv::Mat& frame) {
    if (frame.size() != size_ || frame.type() != CV_8UC3)
        return Error::failed("png display: frame is not " + std::to_string(size_.width) + "x" +
                             std::to_string(size_.height) + " BGR");
    const FlipInfo flip = pacer_.waitForVblank();
    ++shown_;
    bool handOver = false;
    {
        std::lock_guard lock(mutex_);
        frame.copyTo(last_);
        hasLast_ = true;
        if ((shown_ - 1) % static_cast<uint64_t>(everyNth_) == 0) {
            frame.copyTo(pending_);
            pendingIndex_ = shown_ - 1;
            hasPending_ = true;
            handOver = true;
        }
    }
    if (handOver)
        cv_.notify_one();
    return flip;
}

Expected<FlipInfo> PngDisplay::blank() {
    return pacer_.waitForVblank();
}

uint64_t PngDisplay::framesWritten() const {
    std::lock_guard lock(mutex_);
    return written_;
}

void PngDisplay::writerLoop() {
    cv::Mat frame(size_, CV_8UC3);
    std::unique_lock lock(mutex_);
    for (;;) {
        cv_.wait(lock, [this] { return hasPending_ || stopping_; });
        if (!hasPending_ && stopping_)
            return;
        pending_.copyTo(frame);
        const uint64_t index = pendingIndex_;
        hasPending_ = false;
        lock.unlock();
        char name[32];
        std::snprintf(name, sizeof name, "frame_%06llu.png",
                      static_cast<unsigned long long>(index));
        const bool ok = io::writePngAtomically(dir_ / name, frame).ok() &&
                        io::writePngAtomically(dir_ / "last.png", frame).ok();
        lock.lock();
        if (ok)
            ++written_;
    }
}

} // namespace vl::hal
