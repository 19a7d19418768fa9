// segmentation_section.cpp - see segmentation_section.h. Lengths and areas are in pixels of
// the camera image (or of the input image for `veinlight segment`).
#include "daemon/config/segmentation_section.h"

namespace vl::config {

void bindSegmentation(SectionSchema& s, segmentation::SegmentationParams& p) {
    s.add("dark_vessels", p.darkVessels).doc("vessels are darker than their background");
    s.add("log_intensity", p.logIntensity).doc("analyse the log of the intensity");
    s.add("downsample", p.downsample).range(1, 8).doc("work at 1/N of the input resolution");
    s.add("fov_border_px", p.fovBorderPx).range(0.0, 256.0).unit("px").doc("FOV erosion");
    s.add("skin_shading", p.skinShading).doc("divide the scanned skin's shading out");
    s.add("led_ring_offset_x_mm", p.ledRingOffsetMm[0])
        .range(-500.0, 500.0)
        .unit("mm")
        .doc("LED ring centre from the cameras' midpoint, right");
    s.add("led_ring_offset_y_mm", p.ledRingOffsetMm[1])
        .range(-500.0, 500.0)
        .unit("mm")
        .doc("LED ring centre from the cameras' midpoint, down");
    s.add("led_ring_offset_z_mm", p.ledRingOffsetMm[2])
        .range(-500.0, 500.0)
        .unit("mm")
        .doc("LED ring centre from the cameras' midpoint, towards the hand");

    auto& h = p.hand;
    s.add("hand_mask", h.enabled).doc("find the hand when no FOV mask is given");
    s.add("hand_smooth_px", h.smoothPx).range(0.0, 256.0).unit("px").doc("blur before threshold");
    s.add("hand_threshold_scale", h.thresholdScale).range(0.1, 4.0).doc("times Otsu's threshold");
    s.add("hand_finger_width_px", h.fingerWidthPx)
        .range(0.0, 1024.0)
        .unit("px")
        .doc("narrower parts of the hand removed");
    s.add("hand_finger_root_margin_px", h.fingerRootMarginPx)
        .range(0.0, 1024.0)
        .unit("px")
        .doc("margin from the removed fingers");
    s.add("hand_border_px", h.borderPx).range(0.0, 256.0).unit("px").doc("erosion of the mask");
    s.add("hand_min_area_fraction", h.minAreaFraction).range(0.0, 1.0).doc("smaller: no hand");

    s.add("iuwt_first_level", p.iuwt.firstLevel).range(1, 6).doc("finest wavelet plane kept");
    s.add("iuwt_last_level", p.iuwt.lastLevel).range(1, 6).doc("coarsest wavelet plane kept");

    auto& e = p.hessian;
    s.add("sigma_min_px", e.sigmaMinPx).range(0.5, 128.0).unit("px").doc("smallest Hessian scale");
    s.add("sigma_max_px", e.sigmaMaxPx).range(0.5, 256.0).unit("px").doc("largest Hessian scale");
    s.add("scales", e.scales).range(1, 8).doc("Hessian scales");
    s.add("gamma", e.gamma).range(0.0, 3.0).doc("scale normalisation exponent");
    s.add("threshold", e.threshold).range(0.1, 100.0).doc("rough segmentation, noise units");
    s.add("threshold_slope", e.thresholdSlope).range(-3.0, 3.0).doc("per-scale threshold slope");
    s.add("along_px", e.alongPx).range(0.0, 256.0).unit("px").doc("averaging along the vein");
    s.add("low_threshold", e.lowThreshold).range(0.0, 100.0).doc("gap repair, noise units");
    s.add("side_sigmas", e.sideSigmas).range(0.0, 10.0).doc("both-sides test distance, scales");

    auto& c = p.centerline;
    s.add("min_spur_px", c.minSpurPx).range(0.0, 1000.0).unit("px").doc("shorter spurs pruned");
    s.add("min_branch_px", c.minBranchPx).range(0.0, 1000.0).unit("px").doc("isolated, dropped");
    s.add("hole_area_px2", c.holeAreaPx2).range(0.0, 1e6).unit("px^2").doc("holes filled");
    s.add("min_area_px2", c.minAreaPx2).range(0.0, 1e6).unit("px^2").doc("rough specks dropped");
    s.add("gap_max_px", c.gapMaxPx).range(0.0, 1000.0).unit("px").doc("longest end walk");
    s.add("gap_max_weak_px", c.gapMaxWeakPx).range(0.0, 1000.0).unit("px").doc("weak stretch");
    s.add("knot_spacing_px", c.knotSpacingPx).range(1.0, 1000.0).unit("px").doc("spline pieces");
    s.add("sample_spacing_px", c.sampleSpacingPx).range(0.25, 100.0).unit("px").doc("points");
    s.add("smoothness", c.smoothness).range(0.0, 100.0).doc("spline roughness penalty");
    s.add("width_edge_fraction", c.widthEdgeFraction).range(0.05, 0.95).doc("edge level");
    s.add("max_width_px", c.maxWidthPx).range(1.0, 1000.0).unit("px").doc("width clamp");
    s.add("surface_line_half_width_px", c.surfaceLineHalfWidthPx)
        .range(0.0, 32.0)
        .unit("px")
        .doc("skin marks: max profile half-width");
    s.add("profile_fit_max_shift_px", c.profileFitMaxShiftPx)
        .range(0.0, 16.0)
        .unit("px")
        .doc("centreline to the fitted profile centre");
    s.add("profile_fit_along_px", c.profileFitAlongPx)
        .range(0, 16)
        .unit("px")
        .doc("half-length along the line the fitted profile is averaged over");
    s.add("min_branch_contrast", c.minBranchContrast)
        .range(0.0, 1.0)
        .doc("fainter branches (mean IUWT response) left out of the mask");
    s.add("min_branch_contrast_shaded", c.minBranchContrastShaded)
        .range(0.0, 1.0)
        .doc("the same with the skin scan's shading divided out");

    auto& r = p.refine;
    s.add("refine", r.enabled).doc("cluster-based refinement of the mask");
    s.add("region_width_factor", r.regionWidthFactor).range(0.5, 20.0).doc("half-widths");
    s.add("region_margin_px", r.regionMarginPx).range(0.0, 256.0).unit("px").doc("region margin");
    s.add("kmeans_iterations", r.kmeansIterations).range(1, 100).doc("Lloyd iterations");
    s.add("fuzzy_width_factor", r.fuzzyWidthFactor).range(0.0, 20.0).doc("fuzzy kept within");
    s.add("refine_keep_rough", r.keepRough).doc("refined mask keeps the rough segmentation");
    s.add("closing_radius_px", r.closingRadiusPx).range(0.0, 64.0).unit("px").doc("closing");
    s.add("min_component_area_px2", r.minComponentAreaPx2)
        .range(0.0, 1e6)
        .unit("px^2")
        .doc("smaller vein components removed");

    auto& g = p.gmf;
    s.add("gmf_sigma_px", g.sigmaPx).range(0.5, 128.0).unit("px").doc("GMF profile width");
    s.add("gmf_length_px", g.lengthPx).range(1.0, 512.0).unit("px").doc("GMF kernel length");
    s.add("gmf_angles", g.angles).range(1, 64).doc("GMF orientations");
    s.add("gmf_threshold", g.threshold).range(-10.0, 20.0).doc("mean + threshold * std");
    s.add("gmf_min_component_area_px2", g.minComponentAreaPx2)
        .range(0.0, 1e6)
        .unit("px^2")
        .doc("smaller GMF components removed");
}

} // namespace vl::config
