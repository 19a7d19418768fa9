// structured_light_section.cpp - see structured_light_section.h. Contrasts are in 8-bit camera
// levels, lengths in camera pixels unless a key says projector pixels or mm.
#include "daemon/config/structured_light_section.h"

namespace vl::config {

void bindStructuredLight(SectionSchema& s, structured_light::StructuredLightParams& p) {
    auto& d = p.decoder;
    s.add("lit_min_contrast", d.litMinContrast).range(1, 255).unit("DN").doc("lit: white - black");
    s.add("partial_lit_ratio", d.partialLitRatio).range(0.0, 1.0).doc("partly lit: of 3x3 max");
    s.add("bit_min_contrast", d.bitMinContrast).range(0, 255).unit("DN").doc("bit: |pos - neg|");
    s.add("bit_relative_contrast", d.bitRelativeContrast).range(0.0, 1.0).doc("bit: of modulation");
    s.add("separate_global_light", d.separateGlobalLight).doc("direct/global separation");
    s.add("projector_black_level", d.projectorBlackLevel).range(0.0, 0.9).doc("black / white");
    s.add("separation_bits", d.separationBits).range(0, 8).doc("patterns for the separation");
    s.add("separation_skip_finest", d.separationSkipFinest).range(0, 8).doc("finest not used");
    s.add("max_crossing_gap_px", d.maxCrossingGapPx).range(0, 8).unit("px").doc("crossing gap");
    s.add("max_stripe_width_px", d.maxStripeWidthPx).range(1.0, 1000.0).unit("px").doc("stripe");
    s.add("extrapolation_reach_px", d.extrapolationReachPx).range(0, 100).unit("px").doc("reach");

    auto& r = p.reconstruction;
    s.add("use_projector", r.useProjector).doc("camera-projector triangulation");
    s.add("use_stereo", r.useStereo).doc("left-right by equal codes");
    s.add("add_right_only", r.addRightOnly).doc("right-projector points the left misses");
    s.add("stereo_per_pixel", r.stereoPerPixel).doc("stereo depth at every pixel, fused");
    s.add("check_reach_px", r.checkReachPx).range(0.0, 100.0).unit("px").doc("cell check reach");
    s.add("require_precise", r.requirePrecise).doc("only sub-stripe coordinates");
    s.add("max_epipolar_error_px", r.maxEpipolarErrorPx).range(0.1, 50.0).unit("px").doc("codes");
    s.add("max_disagreement_mm", r.maxDisagreementMm).range(0.05, 50.0).unit("mm").doc("outlier");
    s.add("min_depth_mm", r.minDepthMm).range(1.0, 5000.0).unit("mm").doc("nearest skin");
    s.add("max_depth_mm", r.maxDepthMm).range(1.0, 5000.0).unit("mm").doc("farthest skin");
    s.add("min_cell_pixels", r.minCellPixels).range(3, 10000).doc("pixels for a cell's map");
    s.add("min_agreeing_neighbours", r.minAgreeingNeighbours).range(0, 8).doc("isolated points");
    s.add("neighbour_tolerance_mm", r.neighbourToleranceMm).range(0.0, 100.0).unit("mm").doc("nb");
    s.add("max_slope_deg", r.maxSlopeDeg).range(0.0, 89.0).unit("deg").doc("steepest skin");
    s.add("projector_noise_px", r.projectorNoisePx).range(0.001, 10.0).unit("px").doc("fusion");
    s.add("camera_noise_px", r.cameraNoisePx).range(0.001, 10.0).unit("px").doc("fusion");

    auto& m = p.model;
    s.add("grid_step_px", m.gridStepPx).range(1, 64).unit("px").doc("skin model grid");
    s.add("min_points_per_node", m.minPointsPerNode).range(1, 4096).doc("points for a node");
    s.add("fill_passes", m.fillPasses).range(0, 50).doc("hole filling passes");
    s.add("fill_min_neighbours", m.fillMinNeighbours).range(1, 8).doc("neighbours to fill");
    s.add("node_outlier_mm", m.nodeOutlierMm).range(0.0, 1000.0).unit("mm").doc("node outlier");
    s.add("max_query_distance_mm", m.maxQueryDistanceMm).range(0.0, 1000.0).unit("mm").doc("query");

    s.add("min_decoded_share", p.minDecodedShare).range(0.0, 1.0).doc("scan fails below");
}

} // namespace vl::config
