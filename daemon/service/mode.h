// mode.h - the operating modes of the device (DESIGN.md: NIR <-> SCAN, BLANK).
#pragma once

#include <cstdint>

namespace vl::service {

enum class Mode : uint8_t {
    Nir,   // NIR LEDs on, cameras exposed in dark refreshes, vein overlay shown when fresh
    Scan,  // LEDs off, the projector shows the Gray-code patterns, both cameras capture each
    Blank, // projector black: no hand, no calibration, a device lost, or stale data
};

[[nodiscard]] constexpr const char* modeName(Mode m) {
    switch (m) {
    case Mode::Nir:
        return "NIR";
    case Mode::Scan:
        return "SCAN";
    case Mode::Blank:
        return "BLANK";
    }
    return "?";
}

// Why the projector is blank, for the status and the log.
enum class BlankReason : uint8_t { None, NoCalibration, NoHand, DeviceLost, Starting };

[[nodiscard]] constexpr const char* blankReasonName(BlankReason r) {
    switch (r) {
    case BlankReason::None:
        return "";
    case BlankReason::NoCalibration:
        return "no calibration";
    case BlankReason::NoHand:
        return "no hand";
    case BlankReason::DeviceLost:
        return "device lost";
    case BlankReason::Starting:
        return "starting";
    }
    return "?";
}

} // namespace vl::service
