// segmentation_params.h - every parameter of the vein segmentation, with its default.
//
// The defaults are for the device: 1280x1024 NIR frames of the back of a hand, veins 15-40 px
// wide and darker than the skin. config/drive.toml holds the values chosen for retinal
// fundus images (DRIVE training set). Lengths and areas are in pixels of the INPUT image, so
// that changing `downsample` does not change what a value means; the segmenter converts them
// to its working resolution. The daemon binds every field in
// daemon/config/segmentation_section.cpp and config/veinlight.toml documents them.
#pragma once

#include <opencv2/core/matx.hpp>

namespace vl::segmentation {

// Hand (or field-of-view) mask from the NIR image itself: the lit hand against the dark
// background. Used when the caller gives no FOV mask.
struct HandMaskParams {
    bool enabled = true;              // false: the whole frame is analysed
    double smoothPx = 12.0;           // box blur before the threshold, px
    double thresholdScale = 1.0;      // Otsu's threshold, scaled from the darkest value (< 1 takes
                                      // in darker skin)
    double fingerWidthPx = 220.0;     // parts of the mask narrower than this (fingers) are
                                      // removed by an opening, px; 0 = keep them
    double fingerRootMarginPx = 80.0; // ... and so is the hand within this of a removed part
                                      // (the folds at the finger roots), px
    double borderPx = 24.0;           // the mask is eroded by this much: the silhouette's dark rim
                                      // is an edge, not a vein, px
    double minAreaFraction = 0.03;    // a bright region smaller than this share of the frame is
                                      // no hand (empty mask, nothing segmented)

    bool operator==(const HandMaskParams&) const = default;
};

// Isotropic undecimated wavelet transform (a trous, B3-spline). Level j has a scale of about
// 2^j working pixels; the enhanced image is the sum of the wavelet planes firstLevel..lastLevel.
struct IuwtParams {
    int firstLevel = 2; // finer planes hold noise, 1..6
    int lastLevel = 3;  // coarser planes hold illumination, firstLevel..6

    bool operator==(const IuwtParams&) const = default;
};

// Multi-scale Hessian eigen-analysis (the four feature images of the IAS paper).
struct HessianParams {
    double sigmaMinPx = 4.0;  // smallest Gaussian scale, px (about a third of the thinnest vein)
    double sigmaMaxPx = 12.0; // largest scale, px
    int scales = 3;           // scales, geometrically spaced in [sigmaMin, sigmaMax], 1..8
    double gamma = 1.5;       // scale normalisation: response = -sigma^gamma * lambda2
    // Rough segmentation: a pixel is vein when at some scale the normalised response exceeds
    // `threshold` times that scale's noise level (the per-scale threshold t2 of the paper,
    // made relative to a robust noise estimate so that it holds across exposures).
    // Swept again on 2026-12-22 with the faint-branch and stereo rules in place: 2.5 lifts the
    // one-view figures (38 simulated hands, left / right: Dice 0.597 / 0.594 -> 0.610 / 0.617,
    // centreline recall@2px 0.370 / 0.361 -> 0.392 / 0.395, precision 0.609 / 0.604 -> 0.601 /
    // 0.593; held-out hands 41-60 alike), but the 3D veins the device projects are mixed: within
    // 1 mm 0.866 -> 0.853 on those 38 (0.858 -> 0.871 held out), projector pixels within 1 px of
    // the footprint 0.937 -> 0.925. So it stays at 3.0 (segmentation_eval sim, stereo_eval
    // --set threshold=2.5).
    double threshold = 3.0;
    // The per-scale threshold is threshold * (sigma / sigmaMin)^thresholdSlope: < 0 asks less
    // of the coarse scales (wide veins are fewer and smoother than fine noise), > 0 more.
    double thresholdSlope = 0.0;
    // The ratio is averaged along the vein direction over +-alongPx before the threshold
    // (0 = not): integrates faint, straight veins like a matched filter's long kernel, px.
    double alongPx = 0.0;
    // Hysteresis level used to extend centrelines and bridge gaps along the direction image.
    double lowThreshold = 1.5;
    // A vein is darker than the skin on both sides: a centreline branch is dropped when most
    // of its pixels are not darker than the image this many of their scales away on both
    // sides (0 = no test). Removes the one-sided edges at the hand's silhouette.
    double sideSigmas = 2.0;

    bool operator==(const HessianParams&) const = default;
};

// Centrelines: thinning, branch tracing, gap repair, spline fitting, widths.
struct CenterlineParams {
    double minSpurPx = 12.0;        // end branches shorter than this are pruned, px
    double minBranchPx = 24.0;      // isolated branches shorter than this are dropped, px
    double holeAreaPx2 = 64.0;      // holes in the rough segmentation up to this area are filled
    double minAreaPx2 = 64.0;       // rough components below this area are dropped before thinning
    double gapMaxPx = 48.0;         // longest walk from a vein end along the direction image, px
    double gapMaxWeakPx = 16.0;     // longest stretch below lowThreshold a bridge may cross, px
    double knotSpacingPx = 24.0;    // spline piece length, px
    double sampleSpacingPx = 2.0;   // spacing of the output centreline points, px
    double smoothness = 0.01;       // spline roughness penalty (0 = plain least squares)
    double widthEdgeFraction = 0.5; // vein edge where the IUWT profile falls to this fraction
                                    // of its centre value
    double maxWidthPx = 64.0;       // widths are clamped to this, px
    // Marks on the skin: a branch is dropped when, on most of its length, its dark profile
    // across it in the input image recovers half of its depth within this many px of its
    // darkest point. Tissue scattering blurs every vein wider than that; creases and hairs
    // are only lens-blurred (line_profile.h). Input px; 0 = no test (config/drive.toml:
    // retinal vessels are on the surface, thin and sharp).
    double surfaceLineHalfWidthPx = 3.5;
    // The output centreline is moved to the centre of the line's profile in the input image,
    // fitted with a sloping background (line_profile.h), by at most this much, px; 0 = not.
    double profileFitMaxShiftPx = 6.0;
    // The profile for that fit is averaged over +-profileFitAlongPx along the line (input px):
    // a longer average holds the fit against the skin's texture and the sensor's noise. 5
    // against the 2 before (2026-12-24): 30 simulated hands' centreline recall@2px +0.003, and
    // the 3D veins of 38 / 20 hands complete 0.467 -> 0.488 / 0.447 -> 0.477 at the same share
    // within 1 mm (over all their samples 0.880 -> 0.881 / 0.850 -> 0.859); 8 loses the held-out
    // hands' accuracy (0.867 -> 0.837 mean over the hands). 0 .. 16.
    int profileFitAlongPx = 5;
    // A fitted branch whose mean contrast (CenterlinePoint::contrast, the IUWT response at its
    // centre) is below this is marked faint (CenterlineBranch::faint): not in the refined
    // mask, the soft map or the 2D overlay, which have one view only; the stereo matcher may
    // still confirm it in the other view. Most false branches (the valleys between tendon
    // ridges, faint shading lines) are shallower than the veins. Log-intensity units when
    // log_intensity (about the fraction of the light lost); 0 = no test.
    double minBranchContrast = 0.04;
    // The same gate for a frame whose skin-scan shading is divided out (Segmenter::setShading):
    // with the tendons' relief gone the valleys between them no longer look like veins, and a
    // lower gate keeps more of the faint veins.
    double minBranchContrastShaded = 0.02;

    bool operator==(const CenterlineParams&) const = default;
};

// Refinement of the mask around the fitted branches: per-pixel features (vein similarity V,
// IUWT response) clustered by k-means into vein / fuzzy / background.
struct RefineParams {
    bool enabled = true;            // false: the mask is the rough segmentation
    double regionWidthFactor = 2.0; // region = pixels within this many half-widths of a branch
    double regionMarginPx = 4.0;    // ... plus this margin, px
    int kmeansIterations = 8;       // Lloyd iterations (warm-started from the last frame)
    double fuzzyWidthFactor = 1.0;  // fuzzy pixels count as vein within this many half-widths
    bool keepRough = false; // the refined mask keeps the rough segmentation too (the clustering
                            // then only adds vein around the branches)
    double closingRadiusPx = 4.0;       // morphological closing, px
    double minComponentAreaPx2 = 400.0; // smaller vein components are removed, px^2

    bool operator==(const RefineParams&) const = default;
};

// Gaussian matched filter (Chaudhuri et al. 1989), the baseline the IAS paper compares with.
struct GmfParams {
    double sigmaPx = 8.0;   // Gaussian cross-section, px
    double lengthPx = 36.0; // kernel length along the vessel, px
    int angles = 12;        // orientations over 180 degrees
    double threshold = 2.5; // vessel where response > mean + threshold * std (inside the mask)
    double minComponentAreaPx2 = 400.0; // smaller components are removed, px^2

    bool operator==(const GmfParams&) const = default;
};

struct SegmentationParams {
    bool darkVessels = true;  // vessels darker than the background (NIR skin, fundus green)
    bool logIntensity = true; // analyse log(intensity): a vein's contrast then does not
                              // depend on how much light falls on it
    int downsample = 4;       // working resolution = input / downsample (integer, 1..8)
    double fovBorderPx = 0.0; // a given FOV mask is eroded by this much (fundus masks include
                              // the dark rim of the illuminated field), px
    // Where a skin scan is at hand (the daemon's 3D path, `veinlight process`), its relief's
    // shading is divided out of each view's frames first (structured_light/skin_shading.h,
    // Segmenter::setShading). The Segmenter itself only applies a map it is given.
    bool skinShading = true;
    // The LED ring's centre relative to the point halfway between the cameras, in the left
    // camera's frame (x right, y down, z forward), mm: the direction the shading takes the
    // light from (structured_light::SkinShadingParams::lightOffsetMm). 0 for a ring around the
    // rig's axis, as on the reference rig.
    cv::Vec3d ledRingOffsetMm{0.0, 0.0, 0.0};
    HandMaskParams hand;
    IuwtParams iuwt;
    HessianParams hessian;
    CenterlineParams centerline;
    RefineParams refine;
    GmfParams gmf;

    bool operator==(const SegmentationParams&) const = default;
};

} // namespace vl::segmentation
