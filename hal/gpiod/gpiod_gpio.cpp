// gpiod_gpio.cpp
#include "hal/gpiod/gpiod_gpio.h"

#include <cerrno>
#include <cstring>

#include <gpiod.h>

#include "hal/gpiod/gpio_chip_list.h"

namespace vl::hal {

namespace {

constexpr const char* kConsumer = "veinlightd";

bool isOffset(const std::string& s) {
    return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

std::string key(const GpioLineSpec& spec) {
    return "gpio." + spec.role + " \"" + spec.line + "\"";
}

} // namespace

void GpiodGpio::ChipCloser::operator()(gpiod_chip* c) const {
    gpiod_chip_close(c);
}

Expected<std::unique_ptr<GpiodGpio>>
GpiodGpio::open(const std::string& chip, std::vector<GpioLineSpec> lines, Clock& clock) {
    if (lines.size() > kMaxLines)
        return Error::badInput("gpio: at most " + std::to_string(kMaxLines) + " lines");
    auto g = std::make_unique<GpiodGpio>(chip, std::move(lines), clock);
    if (auto s = g->request(); !s)
        return s.error();
    return g;
}

GpiodGpio::GpiodGpio(std::string chip, std::vector<GpioLineSpec> lines, Clock& clock)
    : chipSpec_(std::move(chip))
    , specs_(std::move(lines))
    , clock_(clock) {}

GpiodGpio::~GpiodGpio() {
    release();
}

void GpiodGpio::release() {
    for (size_t i = 0; i < specs_.size(); ++i) {
        if (lines_[i].line)
            gpiod_line_release(lines_[i].line); // drives nothing any more: the LEDs' pull wins
        lines_[i].line = nullptr;
    }
    chip_.reset();
}

Status GpiodGpio::request() {
    release();
    // Label, name, number or path: libgpiod's lookup tries each.
    chip_.reset(gpiod_chip_open_lookup(chipSpec_.c_str()));
    if (!chip_)
        return Error::failed("gpio.chip \"" + chipSpec_ + "\": no such GPIO chip (" +
                             gpioChipSummary(listGpioChips()) + ")");
    chipName_ = gpiod_chip_name(chip_.get());
    chipLabel_ = gpiod_chip_label(chip_.get());
    const unsigned count = gpiod_chip_num_lines(chip_.get());
    const std::string chipText = chipName_ + " [" + chipLabel_ + "]";
    for (size_t i = 0; i < specs_.size(); ++i) {
        const GpioLineSpec& spec = specs_[i];
        gpiod_line* line = nullptr;
        if (isOffset(spec.line)) {
            const unsigned long offset = std::stoul(spec.line);
            if (offset >= count) {
                release();
                return Error::badInput(key(spec) + ": " + chipText + " has " +
                                       std::to_string(count) + " lines (0.." +
                                       std::to_string(count - 1) + ")");
            }
            line = gpiod_chip_get_line(chip_.get(), static_cast<unsigned>(offset));
        } else {
            line = gpiod_chip_find_line(chip_.get(), spec.line.c_str());
            if (!line) {
                std::string named;
                for (const GpioChipInfo& c : listGpioChips())
                    if (c.name == chipName_)
                        for (const GpioLineInfo& l : c.lines)
                            if (!l.name.empty())
                                named += (named.empty() ? "" : ", ") + l.name + " (" +
                                         std::to_string(l.offset) + ")";
                release();
                return Error::badInput(key(spec) + ": no line of that name on " + chipText +
                                       (named.empty() ? " (its lines have no names; give an "
                                                        "offset)"
                                                      : " (named lines: " + named + ")"));
            }
        }
        if (!line) {
            release();
            return Error::failed(key(spec) + ": " + chipText + ": " + std::strerror(errno));
        }
        for (size_t j = 0; j < i; ++j)
            if (lines_[j].line == line) {
                release();
                return Error::badInput(key(spec) + ": the same line as gpio." + specs_[j].role);
            }
        const int flags = spec.activeLow ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
        if (gpiod_line_request_output_flags(line, kConsumer, flags, 0) < 0) {
            const int err = errno;
            const char* holder = gpiod_line_consumer(line);
            const std::string offsetText = std::to_string(gpiod_line_offset(line));
            release();
            if (err == EBUSY)
                return Error::failed(key(spec) + ": line " + offsetText + " of " + chipText +
                                     " is in use by \"" + (holder ? holder : "?") + "\"");
            return Error::failed(key(spec) + ": cannot request line " + offsetText + " of " +
                                 chipText + " as an output: " + std::strerror(err));
        }
        lines_[i].line = line;
        lines_[i].offset = gpiod_line_offset(line);
        lines_[i].active.store(false, std::memory_order_relaxed);
    }
    lost_ = false;
    return {};
}

std::string GpiodGpio::describe() const {
    std::string s = "gpiod " + chipName_ + " [" + chipLabel_ + "]";
    for (size_t i = 0; i < specs_.size(); ++i)
        s += (i ? ", " : ": ") + specs_[i].role + "=" + specs_[i].line + "(" +
             std::to_string(lines_[i].offset) + (specs_[i].activeLow ? ", active low)" : ")");
    return s;
}

unsigned GpiodGpio::offset(int index) const {
    return lines_[static_cast<size_t>(index)].offset;
}

Status GpiodGpio::set(int index, bool active) {
    if (index < 0 || static_cast<size_t>(index) >= specs_.size())
        return Error::failed("gpio: no line " + std::to_string(index));
    const auto i = static_cast<size_t>(index);
    if (lost_) {
        const int64_t now = clock_.nowNs();
        if (now < nextReopenNs_)
            return Error::failed("gpio.chip \"" + chipSpec_ + "\": the chip is gone");
        nextReopenNs_ = now + kNsPerS;
        if (auto s = request(); !s)
            return s;
    }
    LineState& l = lines_[i];
    const int64_t t0 = clock_.nowNs();
    const int r = gpiod_line_set_value(l.line, active ? 1 : 0);
    const int64_t t1 = clock_.nowNs();
    if (r < 0) {
        const int err = errno;
        if (err == ENODEV) {
            lost_ = true;
            nextReopenNs_ = t1 + kNsPerS;
        }
        return Error::failed(key(specs_[i]) + ": setting line " + std::to_string(l.offset) +
                             " of " + chipName_ + " failed: " + std::strerror(err));
    }
    const int64_t took = t1 - t0;
    if (took > l.maxSetNs.load(std::memory_order_relaxed))
        l.maxSetNs.store(took, std::memory_order_relaxed);
    if (l.active.load(std::memory_order_relaxed) != active || l.switches == 0) {
        l.active.store(active, std::memory_order_relaxed);
        l.lastChangeNs.store(t1, std::memory_order_relaxed);
        l.switches.fetch_add(1, std::memory_order_relaxed);
    }
    std::lock_guard lock(historyMutex_);
    history_[historyCount_ % kHistory] = {t1, index, active, static_cast<int32_t>(took)};
    ++historyCount_;
    return {};
}

GpioLineTiming GpiodGpio::timing(int index) const {
    if (index < 0 || static_cast<size_t>(index) >= specs_.size())
        return {};
    const LineState& l = lines_[static_cast<size_t>(index)];
    GpioLineTiming t;
    t.switches = l.switches.load(std::memory_order_relaxed);
    t.active = l.active.load(std::memory_order_relaxed);
    t.lastChangeNs = l.lastChangeNs.load(std::memory_order_relaxed);
    t.maxSetNs = l.maxSetNs.load(std::memory_order_relaxed);
    return t;
}

std::vector<GpioEventRecord> GpiodGpio::events() const {
    std::lock_guard lock(historyMutex_);
    std::vector<GpioEventRecord> out;
    const size_t first = historyCount_ > kHistory ? historyCount_ - kHistory : 0;
    for (size_t i = first; i < historyCount_; ++i)
        out.push_back(history_[i % kHistory]);
    return out;
}

} // namespace vl::hal
