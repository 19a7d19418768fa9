// steady_overlay.h - the projector frames of a resting hand held steady by a vote over the last
// few frames.
//
// Every full reconstruction of a still hand draws slightly different stretches: a faint vein
// matched in one frame and not in the next, a short unmatched stretch placed or not, an end a
// few pixels longer. On simulated still hands 12 % of the drawn pixels changed from one frame to
// the next (track_eval), a flicker the clinician sees and that says nothing about the veins.
// Here a pixel is shown when it was drawn in a majority of the last `frames` frames, with the
// colour of the newest frame that drew it: a stretch missed in one frame stays, one drawn in a
// single frame does not appear. Frames the history does not hold yet count as votes for, so the
// first frames after a reset are shown as drawn.
//
// The vote is only right while every frame in it shows the veins at the same place on the skin:
// the caller resets it whenever the hand moves, the frame is not drawn from the same scan's 3D
// veins, or nothing says whether the hand moved (stereo_overlay_pipeline.h).
//
// Frames are CV_8UC3 at the projector's size, black where nothing is drawn. After the first
// frame nothing is allocated: the history is a ring of copies and a byte per pixel says which of
// them drew it.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace vl::render {

class SteadyOverlay {
public:
    static constexpr int kMaxFrames = 8;

    // `frames`: the frames the vote is over, 1 (off: apply() leaves every frame as drawn) ..
    // kMaxFrames (clamped).
    explicit SteadyOverlay(int frames);

    [[nodiscard]] bool enabled() const { return frames_ > 1; }
    // The frames in the history (0 after reset()).
    [[nodiscard]] int held() const { return held_; }

    // Forgets every frame: the next one is shown as drawn.
    void reset() { held_ = 0; }
    // Takes `frame` (as drawn from this frame's veins) into the history and replaces it by the
    // vote. A frame of another size or type than the last resets the history first.
    void apply(cv::Mat& frame);

private:
    int frames_ = 1;
    int held_ = 0;
    int newest_ = -1;           // the ring slot of the newest frame
    std::vector<cv::Mat> ring_; // the last frames as drawn
    cv::Mat1b drawnBits_;       // bit s: ring slot s drew the pixel
};

} // namespace vl::render
