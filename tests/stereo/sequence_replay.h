// sequence_replay.h - the daemon's overlay pipeline replayed over a simulated sequence
// (`veinlight simulate --kind hand --frames K --motion M`), each projector frame scored against
// that frame's ground truth: what is projected while a hand moves off its skin scan.
//
// The pipeline is built as runtime_factory.cpp builds the worker's (the 3D veins with the 2D
// plane overlay as their fallback); the skin is scanned from the capture's Gray codes (frame 0's
// pose) and its state made as Runtime::decodeScan makes it (surface warp, plane warp at the
// skin's median depth, shading maps). Each NIR pair goes through the pipeline with the worker's
// verdict on whether the hand is still on its scan (SkinFit, fed the left frames as the worker
// feeds it), and a full reconstruction's budget whenever it is.
#pragma once

#include <vector>

#include "daemon/config/config.h"
#include "daemon/service/overlay_pipeline.h"
#include "daemon/service/skin_state.h"
#include "hal/io/capture_dir.h"
#include "hal/sim/capture_renderer.h"
#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"
#include "tests/stereo/simulated_capture.h"
#include "tests/stereo/stereo_metrics.h"

namespace vl::stereo_test {

// The skin state the daemon publishes once it has decoded the capture's scan.
Expected<service::SkinState> scanSkin(const io::Capture& capture, const geometry::Rig& rig,
                                      const config::Config& config);

struct ReplayedFrame {
    int frame = 0;
    bool skinKnown = false; // the skin had reached the pipeline (skinFromFrame)
    bool onScan = false;    // the worker's verdict: the hand is where the skin was scanned
    service::OverlayResult result;
    ProjectorFigures figures; // against this frame's footprint and centreline
    // Of the pixels drawn in this frame or the one before, the share drawn in only one of them
    // (how much the overlay flickers); -1 on the first frame or when neither drew anything.
    double changedShare = -1.0;
};

// `skinFromFrame`: the frame at which the decoded skin reaches the pipeline (the worker sees no
// skin before it, as while a scan is decoded); the scan itself is always of frame 0's pose.
Expected<std::vector<ReplayedFrame>> replaySequence(const SimulatedCapture& sequence,
                                                    const service::SkinState& skin,
                                                    const config::Config& config,
                                                    int skinFromFrame = 0);

// For the tests: `spec`'s sequence rendered into a scratch directory (removed after), its skin
// scanned from its Gray codes and the sequence replayed once per configuration.
Expected<std::vector<std::vector<ReplayedFrame>>>
renderAndReplay(const sim::CaptureSpec& spec, const std::vector<config::Config>& configs);

} // namespace vl::stereo_test
