// list_devices_command.cpp - `veinlight list-devices`: the cameras, GPIO lines and projector
// outputs of this board, named the way the config wants them, so that a service engineer can
// fill in [camera], [gpio] and [display] without guessing device numbers.
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/cli/arg_parser.h"
#include "daemon/cli/commands.h"
#include "hal/drm/drm_card_list.h"
#include "hal/gpiod/gpio_chip_list.h"
#include "hal/libcamera/libcamera_manager.h"
#include "hal/v4l2/v4l2_device_list.h"
#include "hal/v4l2/v4l2_formats.h"

namespace vl::cli {

namespace {

std::string joined(const std::vector<std::string>& v, const char* sep = " ") {
    std::string s;
    for (const std::string& x : v)
        s += (s.empty() ? "" : sep) + x;
    return s;
}

nlohmann::json collect(bool libcamera, std::string& libcameraProblem) {
    nlohmann::json j;
    j["libcamera"] = nlohmann::json::array();
    if (libcamera) {
        auto manager = hal::LibcameraManager::instance();
        if (!manager)
            libcameraProblem = manager.error().message;
        else
            for (const hal::LibcameraCameraInfo& c : (*manager)->cameras(true))
                j["libcamera"].push_back(
                    {{"id", c.id}, {"model", c.model}, {"streams", c.streams}});
    }
    j["v4l2"] = nlohmann::json::array();
    for (const hal::V4l2NodeInfo& n : hal::listV4l2Captures(true)) {
        nlohmann::json formats = nlohmann::json::array();
        for (const hal::V4l2FormatInfo& f : n.formats)
            formats.push_back({{"fourcc", hal::v4l2FourccName(f.fourcc)},
                               {"description", f.description},
                               {"usable", f.convertible},
                               {"sizes", f.sizes}});
        j["v4l2"].push_back({{"path", n.path},
                             {"name", n.name},
                             {"card", n.card},
                             {"driver", n.driver},
                             {"bus", n.busInfo},
                             {"multiplanar", n.multiplanar},
                             {"usable", n.usable},
                             {"formats", formats}});
    }
    j["gpio"] = nlohmann::json::array();
    for (const hal::GpioChipInfo& c : hal::listGpioChips()) {
        nlohmann::json lines = nlohmann::json::array();
        for (const hal::GpioLineInfo& l : c.lines)
            lines.push_back({{"offset", l.offset},
                             {"name", l.name},
                             {"consumer", l.consumer},
                             {"output", l.output},
                             {"active_low", l.activeLow}});
        j["gpio"].push_back(
            {{"name", c.name}, {"label", c.label}, {"path", c.path}, {"lines", lines}});
    }
    j["drm"] = nlohmann::json::array();
    for (const hal::DrmCardInfo& card : hal::listDrmCards()) {
        nlohmann::json connectors = nlohmann::json::array();
        for (const hal::DrmConnectorInfo& k : card.connectors) {
            nlohmann::json modes = nlohmann::json::array();
            for (const hal::DrmModeInfo& m : k.modes)
                modes.push_back({{"mode", m.text()}, {"preferred", m.preferred}});
            connectors.push_back({{"name", k.name}, {"connected", k.connected}, {"modes", modes}});
        }
        j["drm"].push_back({{"path", card.path},
                            {"driver", card.driver},
                            {"kms", card.kms},
                            {"connectors", connectors}});
    }
    return j;
}

void printText(const nlohmann::json& j, const std::string& libcameraProblem, bool libcamera) {
    std::printf("Cameras through libcamera  (camera.backend = \"libcamera\", camera.left/right = "
                "the id in quotes)\n");
    if (!libcamera)
        std::printf("  (not listed: --no-libcamera)\n");
    else if (!libcameraProblem.empty())
        std::printf("  libcamera did not start: %s\n", libcameraProblem.c_str());
    else if (j["libcamera"].empty())
        std::printf("  none\n");
    for (const auto& c : j["libcamera"]) {
        std::printf("  \"%s\"%s\n", c["id"].get<std::string>().c_str(),
                    c["model"].get<std::string>().empty()
                        ? ""
                        : ("  (" + c["model"].get<std::string>() + ")").c_str());
        for (const auto& s : c["streams"])
            std::printf("      %s\n", s.get<std::string>().c_str());
    }

    std::printf("\nV4L2 capture devices  (camera.backend = \"v4l2\", camera.left/right = the "
                "path, or better the node name or bus, which survive renumbering)\n");
    if (j["v4l2"].empty())
        std::printf("  none\n");
    for (const auto& n : j["v4l2"]) {
        std::printf("  %s  node \"%s\"  bus \"%s\"  card \"%s\"  driver %s%s%s\n",
                    n["path"].get<std::string>().c_str(), n["name"].get<std::string>().c_str(),
                    n["bus"].get<std::string>().c_str(), n["card"].get<std::string>().c_str(),
                    n["driver"].get<std::string>().c_str(),
                    n["multiplanar"].get<bool>() ? ", multi-planar" : "",
                    n["usable"].get<bool>() ? "" : "  [no format veinlight can use]");
        std::string unusable;
        for (const auto& f : n["formats"]) {
            if (!f["usable"].get<bool>()) {
                unusable += " " + f["fourcc"].get<std::string>();
                continue;
            }
            std::vector<std::string> sizes = f["sizes"].get<std::vector<std::string>>();
            std::printf("      %-5s %-28s %s\n", f["fourcc"].get<std::string>().c_str(),
                        f["description"].get<std::string>().c_str(), joined(sizes).c_str());
        }
        if (!unusable.empty())
            std::printf("      not usable for gray:%s\n", unusable.c_str());
    }

    std::printf("\nGPIO chips  (gpio.chip = the label or name; gpio.nir_leds / gpio.trigger = "
                "a line name or offset)\n");
    if (j["gpio"].empty())
        std::printf("  none\n");
    for (const auto& c : j["gpio"]) {
        std::printf("  %s  label \"%s\"  %s  %zu lines\n", c["name"].get<std::string>().c_str(),
                    c["label"].get<std::string>().c_str(), c["path"].get<std::string>().c_str(),
                    c["lines"].size());
        for (const auto& l : c["lines"]) {
            const std::string name = l["name"].get<std::string>();
            const std::string consumer = l["consumer"].get<std::string>();
            std::printf("      %3u  %-20s %-6s%s%s\n", l["offset"].get<unsigned>(),
                        name.empty() ? "-" : name.c_str(),
                        l["output"].get<bool>() ? "output" : "input",
                        l["active_low"].get<bool>() ? "  active-low" : "",
                        consumer.empty() ? "" : ("  used by \"" + consumer + "\"").c_str());
        }
    }

    std::printf("\nDisplays  (display.backend = \"kms\", display.card, display.connector = the "
                "connector name, display.mode = WIDTHxHEIGHT[@HZ])\n");
    if (j["drm"].empty())
        std::printf("  none\n");
    for (const auto& card : j["drm"]) {
        std::printf("  %s  driver %s%s\n", card["path"].get<std::string>().c_str(),
                    card["driver"].get<std::string>().c_str(),
                    card["kms"].get<bool>() ? "" : "  (no KMS: a render-only GPU)");
        for (const auto& k : card["connectors"]) {
            std::printf("      %s  %s\n", k["name"].get<std::string>().c_str(),
                        k["connected"].get<bool>() ? "connected" : "disconnected");
            std::string modes;
            int shown = 0;
            for (const auto& m : k["modes"]) {
                if (shown++ == 12) {
                    modes += " ... (" + std::to_string(k["modes"].size()) + " modes)";
                    break;
                }
                modes += " " + m["mode"].get<std::string>() +
                         (m["preferred"].get<bool>() ? " (preferred)" : "");
            }
            if (!modes.empty())
                std::printf("         modes:%s\n", modes.c_str());
        }
    }
}

} // namespace

int runListDevices(int argc, char** argv) {
    ArgParser parser(
        "veinlight list-devices [--json] [--no-libcamera]",
        "Lists what the config's [camera], [gpio] and [display] sections can name on this board:\n"
        "libcamera cameras and V4L2 capture devices with their formats and sizes, GPIO chips\n"
        "and their lines, DRM cards with their connectors and modes. Safe while veinlightd\n"
        "runs (busy devices are shown, not taken).");
    parser.flag("json", "print JSON instead of text")
        .flag("no-libcamera", "do not start libcamera (it can take a few seconds)");
    int status = 0;
    const auto args = parseCommandArgs(parser, "list-devices", argc, argv, status);
    if (!args)
        return status;
    const bool libcamera = !args->has("no-libcamera");
    std::string libcameraProblem;
    const nlohmann::json j = collect(libcamera, libcameraProblem);
    if (args->has("json")) {
        nlohmann::json out = j;
        if (!libcameraProblem.empty())
            out["libcamera_problem"] = libcameraProblem;
        std::printf("%s\n", out.dump(2).c_str());
    } else {
        printText(j, libcameraProblem, libcamera);
    }
    return 0;
}

} // namespace vl::cli
