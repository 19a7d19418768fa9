// skin_state_builder.cpp - see skin_state_builder.h.
#include "daemon/service/skin_state_builder.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <system_error>
#include <thread>

#include <opencv2/core.hpp>

#include "pipeline/render/surface_warp.h"

namespace vl::service {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// Both views' shading maps into `state`, the reasons for those missing into `problems`.
void buildShading(const geometry::Rig& rig, const structured_light::SkinModel& model,
                  const structured_light::SkinShadingParams& params, SkinState& state,
                  std::string& problems) noexcept {
    for (int view = 0; view < 2; ++view) {
        try {
            auto map = structured_light::skinShading(model, rig, view, params);
            if (map)
                state.shading[static_cast<size_t>(view)] = std::move(*map);
            else
                problems += "; " + map.error().message;
        } catch (const std::exception& e) {
            problems += std::string("; shading of the ") + (view == 0 ? "left" : "right") +
                        " view: " + e.what();
        }
    }
}

void buildWarps(const geometry::Rig& rig, const structured_light::SkinModel& model,
                const SkinStateSettings& s, SkinState& state, double& skinShare,
                std::string& problems) noexcept {
    try {
        render::SurfaceWarpStats st;
        auto surface =
            render::buildSurfaceWarp(rig, model, s.workingDistanceMm, 8, &st, s.overlayVeinDepthMm);
        if (surface)
            state.surfaceWarp = std::make_shared<const render::PlaneWarp>(std::move(*surface));
        else
            problems += "; skin warp: " + surface.error().message;
        skinShare = st.skinShare;
        state.medianDepthMm = st.medianDepthMm > 0 ? st.medianDepthMm : s.workingDistanceMm;
        auto plane = render::buildPlaneWarp(rig, state.medianDepthMm, 1.0);
        if (plane)
            state.planeWarp = std::make_shared<const render::PlaneWarp>(std::move(*plane));
        else
            problems += "; plane warp: " + plane.error().message;
    } catch (const std::exception& e) {
        problems += std::string("; warps: ") + e.what();
    }
}

} // namespace

SkinStateSettings SkinStateSettings::fromConfig(const config::Config& config) {
    SkinStateSettings s;
    s.workingDistanceMm = config.pipeline.workingDistanceMm;
    s.overlayVeinDepthMm = config.pipeline.overlay2dVeinDepthMm;
    s.shading = config.segmentation.skinShading;
    s.shadingParams.lightOffsetMm = config.segmentation.ledRingOffsetMm;
    s.threads = std::clamp(config.pipeline.threads, 1, 2);
    return s;
}

std::shared_ptr<SkinState> buildSkinState(const geometry::Rig& rig,
                                          std::shared_ptr<const structured_light::SkinModel> model,
                                          uint32_t scanId, const SkinStateSettings& settings,
                                          SkinStateReport* report) {
    auto state = std::make_shared<SkinState>();
    state->scanId = scanId;
    state->model = std::move(model);
    SkinStateReport r;
    if (!state->model) {
        state->medianDepthMm = settings.workingDistanceMm;
        r.problems = "no skin model";
        if (report)
            *report = r;
        return state;
    }
    const structured_light::SkinModel& skin = *state->model;
    std::string shadingProblems;
    std::optional<std::jthread> helper;
    if (settings.shading && settings.threads >= 2) {
        try {
            helper.emplace([&]() noexcept {
                const Clock::time_point t = Clock::now();
                buildShading(rig, skin, settings.shadingParams, *state, shadingProblems);
                r.shadingMs = msSince(t);
            });
        } catch (const std::system_error&) {
            helper.reset(); // made below on this thread
        }
    }
    const Clock::time_point warpStart = Clock::now();
    buildWarps(rig, skin, settings, *state, r.skinShare, r.problems);
    r.warpMs = msSince(warpStart);
    if (helper) {
        helper.reset(); // joins
        r.shadingBeside = true;
    } else if (settings.shading) {
        const Clock::time_point t = Clock::now();
        buildShading(rig, skin, settings.shadingParams, *state, shadingProblems);
        r.shadingMs = msSince(t);
    }
    r.problems += shadingProblems;
    if (r.problems.starts_with("; "))
        r.problems.erase(0, 2);
    if (report)
        *report = std::move(r);
    return state;
}

} // namespace vl::service
