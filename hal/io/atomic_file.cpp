// atomic_file.cpp - temporary file + fsync + rename.
#include "hal/io/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

namespace vl::io {

namespace fs = std::filesystem;

namespace {

std::string errnoText(int err) {
    return std::strerror(err);
}

fs::path temporaryFor(const fs::path& target) {
    static std::atomic<unsigned> counter{0};
    return target.parent_path() /
           ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
            std::to_string(counter.fetch_add(1)));
}

// Writes bytes to a new file and fsyncs it; removes the file on failure.
Status writeNewFile(const fs::path& path, std::span<const char> bytes) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
        return Error::failed(path.string() + ": cannot create: " + errnoText(errno));
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            const int err = errno;
            ::close(fd);
            ::unlink(path.c_str());
            return Error::failed(path.string() + ": write failed: " + errnoText(err));
        }
        done += static_cast<size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0) {
        const int err = errno;
        ::unlink(path.c_str());
        return Error::failed(path.string() + ": cannot flush: " + errnoText(err));
    }
    return {};
}

Status renameInto(const fs::path& from, const fs::path& to) {
    if (::rename(from.c_str(), to.c_str()) != 0) {
        const int err = errno;
        ::unlink(from.c_str());
        return Error::failed(to.string() + ": cannot rename into place: " + errnoText(err));
    }
    return {};
}

Expected<std::vector<uchar>> encodePng(const fs::path& path, const cv::Mat& image) {
    if (image.empty())
        return Error::failed(path.string() + ": empty image");
    std::vector<uchar> png;
    try {
        if (!cv::imencode(".png", image, png))
            return Error::failed(path.string() + ": PNG encoding failed");
    } catch (const cv::Exception& e) {
        return Error::failed(path.string() + ": PNG encoding failed: " + e.what());
    }
    return png;
}

Status writeBytesAtomically(const fs::path& path, std::span<const char> bytes) {
    const fs::path tmp = temporaryFor(path);
    if (auto s = writeNewFile(tmp, bytes); !s)
        return s;
    return renameInto(tmp, path);
}

} // namespace

Status writeFileAtomically(const fs::path& path, std::string_view text) {
    return writeBytesAtomically(path, std::span<const char>(text.data(), text.size()));
}

Status writePngAtomically(const fs::path& path, const cv::Mat& image) {
    auto png = encodePng(path, image);
    if (!png)
        return png.error();
    return writeBytesAtomically(
        path, std::span<const char>(reinterpret_cast<const char*>(png->data()), png->size()));
}

OutputSet::OutputSet(fs::path directory)
    : directory_(std::move(directory)) {}

OutputSet::~OutputSet() {
    if (committed_)
        return;
    for (const Staged& s : staged_)
        ::unlink(s.temporary.c_str());
}

Status OutputSet::add(const std::string& name, std::string_view bytes) {
    std::error_code ec;
    fs::create_directories(directory_, ec);
    if (ec)
        return Error::failed(directory_.string() + ": cannot create directory: " + ec.message());
    const fs::path target = directory_ / name;
    const fs::path tmp = temporaryFor(target);
    if (auto s = writeNewFile(tmp, std::span<const char>(bytes.data(), bytes.size())); !s)
        return s;
    staged_.push_back({tmp, target});
    return {};
}

Status OutputSet::addPng(const std::string& name, const cv::Mat& image) {
    auto png = encodePng(directory_ / name, image);
    if (!png)
        return png.error();
    return add(name, std::string_view(reinterpret_cast<const char*>(png->data()), png->size()));
}

Status OutputSet::commit() {
    for (size_t i = 0; i < staged_.size(); ++i) {
        if (::rename(staged_[i].temporary.c_str(), staged_[i].target.c_str()) != 0) {
            const int err = errno;
            for (size_t j = i; j < staged_.size(); ++j)
                ::unlink(staged_[j].temporary.c_str());
            committed_ = true;
            return Error::failed(staged_[i].target.string() +
                                 ": cannot rename into place: " + errnoText(err));
        }
    }
    committed_ = true;
    return {};
}

} // namespace vl::io
