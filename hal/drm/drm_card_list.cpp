// drm_card_list.cpp
#include "hal/drm/drm_card_list.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <memory>

#include <xf86drm.h>

#include "hal/core/unique_fd.h"

namespace vl::hal {

double DrmModeInfo::refreshHz() const {
    if (mode.htotal == 0 || mode.vtotal == 0)
        return mode.vrefresh;
    double hz = mode.clock * 1000.0 / (static_cast<double>(mode.htotal) * mode.vtotal);
    if (mode.flags & DRM_MODE_FLAG_INTERLACE)
        hz *= 2;
    if (mode.flags & DRM_MODE_FLAG_DBLSCAN)
        hz /= 2;
    return hz;
}

std::string DrmModeInfo::text() const {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%dx%d@%.2f", width(), height(), refreshHz());
    return buf;
}

std::string drmConnectorName(uint32_t type, uint32_t typeId) {
    const char* t = drmModeGetConnectorTypeName(type);
    return std::string(t ? t : "Unknown") + "-" + std::to_string(typeId);
}

std::vector<DrmCardInfo> listDrmCards() {
    std::vector<std::pair<int, std::string>> nodes;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/dev/dri", ec)) {
        const std::string n = e.path().filename().string();
        if (n.rfind("card", 0) == 0 && n.size() > 4 &&
            std::all_of(n.begin() + 4, n.end(), [](char c) { return c >= '0' && c <= '9'; }))
            nodes.emplace_back(std::stoi(n.substr(4)), e.path().string());
    }
    std::sort(nodes.begin(), nodes.end());
    std::vector<DrmCardInfo> out;
    for (const auto& [num, path] : nodes) {
        UniqueFd fd(::open(path.c_str(), O_RDWR | O_CLOEXEC));
        if (!fd)
            continue;
        DrmCardInfo card;
        card.path = path;
        if (drmVersionPtr v = drmGetVersion(fd.get())) {
            card.driver = std::string(v->name, static_cast<size_t>(v->name_len));
            drmFreeVersion(v);
        }
        uint64_t dumb = 0;
        std::unique_ptr<drmModeRes, decltype(&drmModeFreeResources)> res(
            drmModeGetResources(fd.get()), drmModeFreeResources);
        card.kms = drmGetCap(fd.get(), DRM_CAP_DUMB_BUFFER, &dumb) == 0 && dumb && res &&
                   res->count_connectors > 0 && res->count_crtcs > 0;
        for (int i = 0; res && i < res->count_connectors; ++i) {
            // drmModeGetConnectorCurrent: the kernel's last probe, without forcing a new one
            // (a probe can take a DDC read per connector, and needs master).
            std::unique_ptr<drmModeConnector, decltype(&drmModeFreeConnector)> c(
                drmModeGetConnectorCurrent(fd.get(), res->connectors[i]), drmModeFreeConnector);
            if (!c)
                continue;
            DrmConnectorInfo ci;
            ci.id = c->connector_id;
            ci.name = drmConnectorName(c->connector_type, c->connector_type_id);
            ci.connected = c->connection == DRM_MODE_CONNECTED;
            for (int m = 0; m < c->count_modes; ++m)
                ci.modes.push_back(
                    {c->modes[m], (c->modes[m].type & DRM_MODE_TYPE_PREFERRED) != 0});
            card.connectors.push_back(std::move(ci));
        }
        out.push_back(std::move(card));
    }
    return out;
}

std::string drmCardSummary(const std::vector<DrmCardInfo>& cards) {
    if (cards.empty())
        return "no DRM card here";
    std::string s;
    for (const DrmCardInfo& c : cards) {
        s += (s.empty() ? "" : "; ") + c.path + " (" + c.driver + (c.kms ? "" : ", no KMS");
        for (const DrmConnectorInfo& k : c.connectors)
            s += ", " + k.name + (k.connected ? " connected" : " disconnected");
        s += ")";
    }
    return s;
}

Expected<DrmModeInfo> pickDrmMode(const DrmConnectorInfo& c, const std::string& spec) {
    if (c.modes.empty())
        return Error::failed("display.connector " + c.name + ": no modes (is the projector on?)");
    if (spec == "auto") {
        for (const DrmModeInfo& m : c.modes)
            if (m.preferred)
                return m;
        return c.modes.front();
    }
    int w = 0, h = 0, used = 0;
    double hz = 0;
    bool withRate = false;
    bool ok = std::sscanf(spec.c_str(), "%dx%d%n", &w, &h, &used) == 2 && w > 0 && h > 0;
    if (ok && static_cast<size_t>(used) < spec.size()) {
        int more = 0;
        withRate = std::sscanf(spec.c_str() + used, "@%lf%n", &hz, &more) == 1;
        ok = withRate && static_cast<size_t>(used + more) == spec.size() && hz > 0;
    }
    if (!ok)
        return Error::badInput("display.mode \"" + spec + "\": not WIDTHxHEIGHT[@HZ] or auto");
    for (const DrmModeInfo& m : c.modes)
        if (m.width() == w && m.height() == h && (!withRate || std::abs(m.refreshHz() - hz) < 0.5))
            return m;
    std::string list;
    for (const DrmModeInfo& m : c.modes)
        list += (list.empty() ? "" : ", ") + m.text();
    return Error::badInput("display.mode \"" + spec + "\": " + c.name + " has no such mode (" +
                           list + ")");
}

} // namespace vl::hal
