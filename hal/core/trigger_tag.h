// trigger_tag.h - what a camera trigger means, packed into the 64-bit tag every frame carries.
//
// The output thread triggers the cameras at the start of a projector refresh and tags the
// trigger with what the projector shows in it: a dark refresh for a NIR frame, or pattern k
// of scan s. The tag comes back on the frame, so each captured frame is tied to the pattern on
// screen by sequence, not by timing guesses.
#pragma once

#include <cstdint>

namespace vl::hal {

struct TriggerTag {
    enum class Kind : uint8_t {
        None = 0,    // free-running frame
        Nir = 1,     // dark refresh, NIR LEDs on
        Pattern = 2, // scan pattern `pattern` (GrayCodeLayout::patternAt order), LEDs off
        Check = 3,   // scan check frame: the white pattern again, to detect motion mid-scan
    };
    Kind kind = Kind::None;
    uint16_t pattern = 0;
    uint16_t scan = 0;    // scan number (wraps)
    uint32_t refresh = 0; // projector refresh counter (wraps)

    [[nodiscard]] constexpr uint64_t encode() const {
        return static_cast<uint64_t>(kind) | static_cast<uint64_t>(pattern) << 8 |
               static_cast<uint64_t>(scan) << 24 | static_cast<uint64_t>(refresh) << 40;
    }
    [[nodiscard]] static constexpr TriggerTag decode(uint64_t v) {
        TriggerTag t;
        t.kind = static_cast<Kind>(v & 0xff);
        t.pattern = static_cast<uint16_t>((v >> 8) & 0xffff);
        t.scan = static_cast<uint16_t>((v >> 24) & 0xffff);
        t.refresh = static_cast<uint32_t>((v >> 40) & 0xffffff);
        return t;
    }
};

} // namespace vl::hal
