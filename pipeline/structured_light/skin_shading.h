// skin_shading.h - how the relief of the scanned skin shades a camera's NIR image.
//
// The LED ring lights the skin from beside the cameras, so a patch of skin turned away from it
// (the flank of a tendon, the slope of the dorsum towards the wrist or the knuckles) is darker
// by the cosine between its normal and the direction to the light: Lambert's law, which skin
// under 850 nm light follows closely (most of it re-emerges after scattering). The tendons'
// relief shades the skin on the scale of the veins and moves their dips, and the valleys
// between tendons look like veins (docs/simulator.md, "What each part of the hand costs"). The
// skin scan measures that relief to a few hundredths of a millimetre, so the shading can be
// predicted per pixel and divided out of every NIR frame until the hand moves: the segmenter
// takes the map (Segmenter::setShading).
//
// The ring's LEDs all sit within a few centimetres of its centre, 35 cm from the hand: the sum
// of their n . l is n . (the sum of their l), and that points at the ring's centre to within a
// few degrees; the map uses that one direction. The beam's falloff and the vignetting are smooth
// over the hand and are left to the segmentation's own band-pass (IUWT, the Hessian's scales).
//
// The skin model is a grid over the left image, so the left map reads it at each sample; the
// right map splats the left grid's points into the right image (a projection each, where a
// ray through the model per sample took four times as long). Both maps of a 1280x1024 rig take
// about 50 ms (stereo_eval's "skin shading" line).
#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/structured_light/skin_model.h"

namespace vl::structured_light {

struct SkinShadingParams {
    // The LED ring's centre, left camera frame, mm; unset = halfway between the two cameras
    // (the ring sits around the rig's axis) moved by lightOffsetMm.
    std::optional<cv::Vec3d> lightMm;
    cv::Vec3d lightOffsetMm{0.0, 0.0, 0.0};
    // Pixels between the map's samples (the skin model's nodes are 4 px apart).
    int stepPx = 4;
    // The cosine is not taken below this: a grazing patch would be amplified without bound,
    // and its noise with it.
    double minCosine = 0.3;
};

// The relative shading of each pixel of `view` (CV_32FC1 at the camera's size, median 1 over
// the skin the scan saw; beyond it, the nearest skin's value, so the map has no edge). view:
// 0 = left, 1 = right. BadInput when the skin model is empty or sees nothing of that view.
Expected<cv::Mat1f> skinShading(const SkinModel& skin, const geometry::Rig& rig, int view,
                                const SkinShadingParams& params = {});

} // namespace vl::structured_light
