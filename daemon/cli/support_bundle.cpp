// support_bundle.cpp - collects the bundle's files into a TarGzWriter and writes it atomically.
#include "daemon/cli/support_bundle.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <gnu/libc-version.h>
#include <map>
#include <set>
#include <sstream>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <spdlog/version.h>
#include <toml++/toml.h>

#include "daemon/cli/tar_gz_writer.h"
#include "daemon/config/config_loader.h"
#include "hal/io/atomic_file.h"

namespace vl::cli {

namespace fs = std::filesystem;

namespace {

// A file larger than this is listed in the manifest but not copied: a runaway file must not
// make a bundle too big to pull over a slow link. Rotated logs are 10 MiB by default.
constexpr uintmax_t kMaxFileBytes = 64ULL * 1024 * 1024;
// Per command of the system/ part; journalctl on a large journal is the slow one.
constexpr const char* kCommandTimeout = "20";

bool isImage(const fs::path& p) {
    static const std::set<std::string> kImageExtensions{".png",  ".pgm", ".ppm",  ".pnm", ".tif",
                                                        ".tiff", ".jpg", ".jpeg", ".bmp", ".raw"};
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return kImageExtensions.count(ext) != 0;
}

// Seconds since the epoch; libstdc++ 12 has no clock_cast for file_time_type.
int64_t mtimeOf(const fs::path& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 ? static_cast<int64_t>(st.st_mtime) : 0;
}

Expected<std::string> readWholeFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in)
        return Error::failed(p.string() + ": cannot open");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad())
        return Error::failed(p.string() + ": read error");
    return text.str();
}

// "20250131T235959Z" for the archive's folder name (no ':' - some tar and scp setups mind).
std::string compactUtc(std::time_t t) {
    std::tm tm{};
    gmtime_r(&t, &tm);
    std::array<char, 32> buf{};
    std::strftime(buf.data(), buf.size(), "%Y%m%dT%H%M%SZ", &tm);
    return buf.data();
}

std::string readableUtc(std::time_t t) {
    std::tm tm{};
    gmtime_r(&t, &tm);
    std::array<char, 32> buf{};
    std::strftime(buf.data(), buf.size(), "%Y-%m-%d %H:%M:%S UTC", &tm);
    return buf.data();
}

std::string hostName() {
    std::array<char, 256> buf{};
    if (::gethostname(buf.data(), buf.size() - 1) != 0 || buf[0] == '\0')
        return "unknown";
    std::string h = buf.data();
    for (char& c : h)
        if (c == '/' || c == ' ')
            c = '_';
    return h;
}

// Runs a fixed shell command line (never built from user input) and returns its output.
std::string runCommand(const std::string& commandLine) {
    const std::string full =
        std::string("timeout ") + kCommandTimeout + " " + commandLine + " 2>&1";
    FILE* pipe = ::popen(full.c_str(), "r");
    if (!pipe)
        return "(could not run: " + commandLine + ")\n";
    std::string out;
    std::array<char, 4096> buf{};
    size_t n = 0;
    while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0)
        out.append(buf.data(), n);
    const int status = ::pclose(pipe);
    return "$ " + commandLine + "\n" + out +
           (status == 0 ? "" : fmt::format("(exit status {})\n", WEXITSTATUS(status)));
}

class Collector {
public:
    Collector(std::string root, int framesPerDir)
        : root_(std::move(root))
        , frames_(framesPerDir) {}

    void addText(const std::string& name, const std::string& text) {
        add(name, text, std::time(nullptr));
    }

    // Copies one file; a missing or unreadable file becomes a note.
    void addFile(const std::string& name, const fs::path& source) {
        std::error_code ec;
        const uintmax_t size = fs::file_size(source, ec);
        if (ec) {
            note(source.string() + ": " + ec.message());
            return;
        }
        if (size > kMaxFileBytes) {
            note(fmt::format("{}: {} bytes, over the {} MiB limit: left out", source.string(), size,
                             kMaxFileBytes >> 20U));
            return;
        }
        auto bytes = readWholeFile(source);
        if (!bytes) {
            note(bytes.error().message);
            return;
        }
        add(name, *bytes, mtimeOf(source));
        copied_.insert(fs::weakly_canonical(source, ec).string());
    }

    // Copies a folder's tree below `prefix`: every file, but of the images in each folder only
    // the newest framesPerDir (a frames folder can hold thousands). `skip` is not entered.
    void addTree(const std::string& prefix, const fs::path& dir, const std::set<fs::path>& skip) {
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) {
            note(dir.string() + ": no such directory");
            return;
        }
        std::map<fs::path, std::vector<fs::path>> images; // folder -> its image files
        auto it = fs::recursive_directory_iterator(
            dir, fs::directory_options::skip_permission_denied, ec);
        if (ec) {
            note(dir.string() + ": " + ec.message());
            return;
        }
        for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
            if (ec) {
                note(dir.string() + ": " + ec.message());
                break;
            }
            const fs::path p = it->path();
            if (it->is_directory(ec)) {
                if (skip.count(fs::weakly_canonical(p, ec)) != 0)
                    it.disable_recursion_pending();
                continue;
            }
            if (!it->is_regular_file(ec))
                continue;
            if (isImage(p))
                images[p.parent_path()].push_back(p);
            else
                addFile(prefix + "/" + fs::relative(p, dir, ec).generic_string(), p);
        }
        for (auto& [folder, files] : images) {
            std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
                const int64_t ta = mtimeOf(a), tb = mtimeOf(b);
                return ta != tb ? ta > tb : a.filename() > b.filename();
            });
            if (files.size() > static_cast<size_t>(frames_)) {
                note(fmt::format("{}: {} images, the newest {} included", folder.string(),
                                 files.size(), frames_));
                files.resize(static_cast<size_t>(frames_));
            }
            for (const fs::path& p : files)
                addFile(prefix + "/" + fs::relative(p, dir, ec).generic_string(), p);
        }
    }

    void note(std::string text) { notes_.push_back(std::move(text)); }
    [[nodiscard]] bool copied(const fs::path& p) const {
        std::error_code ec;
        return copied_.count(fs::weakly_canonical(p, ec).string()) != 0;
    }

    Expected<std::string> finish(SupportBundleReport& report) {
        if (failure_)
            return *failure_;
        std::string manifest = "veinlight support bundle, made " + readableUtc(std::time(nullptr)) +
                               " on " + hostName() + "\n\nfiles:\n";
        for (const auto& [name, size] : sizes_)
            manifest += fmt::format("  {:>12}  {}\n", size, name);
        manifest += "\nmissing or left out:\n";
        if (notes_.empty())
            manifest += "  (nothing)\n";
        for (const std::string& n : notes_)
            manifest += "  " + n + "\n";
        add("MANIFEST.txt", manifest, std::time(nullptr));
        if (failure_)
            return *failure_;
        report.root = root_;
        for (const auto& [name, size] : sizes_)
            report.entries.push_back(name);
        report.notes = notes_;
        return tar_.finish();
    }

private:
    void add(const std::string& name, std::string_view bytes, int64_t mtime) {
        if (failure_)
            return;
        if (auto s = tar_.add(root_ + "/" + name, bytes, mtime); !s)
            failure_ = s.error();
        else
            sizes_.emplace_back(name, bytes.size());
    }

    std::string root_;
    int frames_;
    TarGzWriter tar_;
    std::vector<std::pair<std::string, size_t>> sizes_;
    std::vector<std::string> notes_;
    std::set<std::string> copied_;
    std::optional<Error> failure_;
};

std::string versionsText() {
    std::string v = fmt::format("veinlight {}\n", VEINLIGHT_VERSION);
    utsname u{};
    if (::uname(&u) == 0)
        v += fmt::format("kernel {} {} {} {}\n", u.sysname, u.release, u.version, u.machine);
    v += fmt::format("host {}\n", hostName());
    v += fmt::format("glibc {}\n", gnu_get_libc_version());
    v += fmt::format("built with GCC {} for {}\n", __VERSION__,
#if defined(__aarch64__)
                     "aarch64"
#elif defined(__x86_64__)
                     "x86_64"
#else
                     "another architecture"
#endif
    );
    v += fmt::format("OpenCV {} (built against {})\n", cv::getVersionString(), CV_VERSION);
    v += fmt::format("OpenCV SIMD at run time: NEON={} SSE4.2={} AVX2={}\n",
                     cv::checkHardwareSupport(CV_CPU_NEON), cv::checkHardwareSupport(CV_CPU_SSE4_2),
                     cv::checkHardwareSupport(CV_CPU_AVX2));
    v += fmt::format("fmt {}.{}.{}\n", FMT_VERSION / 10000, FMT_VERSION / 100 % 100,
                     FMT_VERSION % 100);
    v += fmt::format("spdlog {}.{}.{}\n", SPDLOG_VER_MAJOR, SPDLOG_VER_MINOR, SPDLOG_VER_PATCH);
    v += fmt::format("toml++ {}.{}.{}\n", TOML_LIB_MAJOR, TOML_LIB_MINOR, TOML_LIB_PATCH);
    v += fmt::format("nlohmann_json {}.{}.{}\n", NLOHMANN_JSON_VERSION_MAJOR,
                     NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH);
    v += "(libcamera, libgpiod, libdrm and the rest: system/packages.txt)\n";
    return v;
}

} // namespace

Expected<SupportBundleReport> writeSupportBundle(const SupportBundleOptions& options) {
    if (options.out.empty())
        return Error::badInput("--out: the bundle's file name is required");
    std::error_code ec;
    const fs::path outDir =
        options.out.parent_path().empty() ? fs::path(".") : options.out.parent_path();
    if (!fs::is_directory(outDir, ec))
        return Error::failed(options.out.string() + ": folder " + outDir.string() +
                             " does not exist");
    if (fs::is_directory(options.out, ec))
        return Error::badInput(options.out.string() + ": is a folder, expected a file name");

    const std::time_t now = std::time(nullptr);
    const std::string root = "veinlight-support-" + hostName() + "-" + compactUtc(now);
    Collector c(root, std::max(options.framesPerDir, 0));

    // The config: the file as it is, the check's verdict, and the effective values. A config
    // that does not load still leaves the device defaults for the folders below.
    config::Config cfg;
    if (fs::exists(options.config, ec)) {
        c.addFile("config/" + options.config.filename().string(), options.config);
        const config::LoadReport r = config::loadConfig(options.config.string());
        std::string check = r.ok() ? options.config.string() + ": ok\n" : std::string();
        for (const std::string& e : r.errors)
            check += e + "\n";
        c.addText("config/check.txt", check);
        if (r.ok()) {
            cfg = r.config;
            c.addText("config/effective.toml", config::formatConfig(cfg));
        } else {
            c.note(options.config.string() + ": does not pass the check (config/check.txt); "
                                             "folders from the device defaults");
        }
    } else {
        c.note(options.config.string() + ": no such file; folders from the device defaults");
    }
    const fs::path stateDir = options.stateDir.value_or(cfg.metrics.stateDir);
    const fs::path logDir = options.logDir.value_or(cfg.log.dir);
    const fs::path calibration = cfg.pipeline.calibration;
    const fs::path displayDir = cfg.display.dir;

    c.addText("versions.txt", versionsText());
    c.addText("opencv-build-info.txt", cv::getBuildInformation());

    // The calibration, under its own name, wherever the config keeps it.
    if (!calibration.empty()) {
        if (fs::is_regular_file(calibration, ec))
            c.addFile("calibration/" + calibration.filename().string(), calibration);
        else
            c.note(calibration.string() + " (pipeline.calibration): no such file");
    }

    // The state directory: status.json and whatever captures and frames it holds. The log
    // folder is collected under logs/ even when it lies inside.
    std::set<fs::path> skip;
    skip.insert(fs::weakly_canonical(logDir, ec));
    c.addTree("state", stateDir, skip);
    if (!fs::exists(stateDir / "status.json", ec))
        c.note((stateDir / "status.json").string() +
               ": no status file (veinlightd has not run with this state_dir)");

    // The png display's frames, if they are not in the state directory already.
    if (fs::is_directory(displayDir, ec)) {
        const fs::path canonicalDisplay = fs::weakly_canonical(displayDir, ec);
        const fs::path canonicalState = fs::weakly_canonical(stateDir, ec);
        const auto rel = canonicalDisplay.lexically_relative(canonicalState);
        const bool insideState = !rel.empty() && *rel.begin() != "..";
        if (!insideState)
            c.addTree("frames/display", displayDir, {});
    }

    c.addTree("logs", logDir, {});

    if (options.system) {
        c.addText("system/journal.txt",
                  runCommand("journalctl --unit=veinlight.service --lines=5000 --no-pager "
                             "--output=short-iso"));
        c.addText("system/systemctl-status.txt",
                  runCommand("systemctl status veinlight.service --no-pager --full --lines=50"));
        c.addText("system/packages.txt",
                  runCommand("dpkg-query --show --showformat='${Package} ${Version} "
                             "${Architecture} ${db:Status-Abbrev}\\n' veinlight 'libopencv-*4*' "
                             "'libcamera0*' 'libgpiod2' 'libdrm2' 'libsystemd0' 'libspdlog1*' "
                             "'libfmt9' 'libc6' 'libstdc++6' 'linux-image-*'"));
        c.addText("system/devices.txt",
                  runCommand("sh -c 'id veinlight; ls -l /dev/video* /dev/media* /dev/dri/* "
                             "/dev/gpiochip* /dev/dma_heap/*'"));
        c.addText("system/uptime-and-disk.txt",
                  runCommand("sh -c 'uptime; df -h / /var/lib/veinlight /var/log/veinlight'"));
    }

    SupportBundleReport report;
    auto bytes = c.finish(report);
    if (!bytes)
        return bytes.error().in(options.out.string());
    if (auto s = io::writeFileAtomically(options.out, *bytes); !s)
        return s.error();
    report.bytes = bytes->size();
    return report;
}

} // namespace vl::cli
