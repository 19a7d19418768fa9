// stereo_section.cpp - see stereo_section.h. Image lengths are in pixels of the camera images
// (or of the rectified pair), 3D lengths in mm.
#include "daemon/config/stereo_section.h"

namespace vl::config {

void bindStereo(SectionSchema& s, stereo::StereoParams& p) {
    using stereo::PriorSource;
    auto& pr = p.prior;
    s.addChoice("prior", pr.source,
                {{"plane", PriorSource::Plane},
                 {"skinplane", PriorSource::SkinPlane},
                 {"skinsurface", PriorSource::SkinSurface}},
                "initial left-right transfer");
    s.add("working_distance_mm", pr.workingDistanceMm).range(50.0, 2000.0).unit("mm").doc("plane");
    s.add("vein_depth_mm", pr.veinDepthMm).range(0.0, 20.0).unit("mm").doc("assumed vein depth");
    s.add("max_grazing_deg", pr.maxGrazingDeg).range(0.0, 90.0).unit("deg").doc("silhouette");
    s.add("skin_samples", pr.skinSamples).range(2, 256).doc("skin nodes per axis for the fit");

    auto& m = p.match;
    s.add("initial_max_difference_px", m.initialMaxDifferencePx)
        .range(0.5, 500.0)
        .unit("px")
        .doc("D limit, round 0");
    s.add("skin_max_difference_px", m.skinMaxDifferencePx)
        .range(0.5, 500.0)
        .unit("px")
        .doc("D limit with the skin prior");
    s.add("min_difference_px", m.minDifferencePx).range(0.1, 500.0).unit("px").doc("D limit floor");
    s.add("difference_sigmas", m.differenceSigmas).range(0.5, 50.0).doc("D limit in spreads");
    s.add("sweep_range_px", m.sweepRangePx).range(0.0, 2000.0).unit("px").doc("disparity sweep");
    s.add("sweep_step_px", m.sweepStepPx).range(1.0, 500.0).unit("px").doc("sweep step");
    s.add("refinements", m.refinements).range(0, 10).doc("transfer refinements");
    s.add("max_angle_deg", m.maxAngleDeg).range(1.0, 90.0).unit("deg").doc("direction difference");
    s.add("min_epipolar_angle_deg", m.minEpipolarAngleDeg)
        .range(0.0, 89.0)
        .unit("deg")
        .doc("interpolated below");
    s.add("max_candidates", m.maxCandidates).range(1, 64).doc("candidates per point");
    s.add("break_px", m.breakPx).range(0.0, 100.0).unit("px").doc("disparity jump of a run");
    s.add("max_disparity_slope", m.maxDisparitySlope).range(0.0, 10.0).doc("px per px");
    s.add("smooth_px", m.smoothPx).range(0.01, 100.0).unit("px").doc("disparity change cost");
    s.add("unmatched_cost", m.unmatchedCost).range(0.0, 100.0).doc("cost of an unmatched point");
    s.add("run_start_cost", m.runStartCost).range(0.0, 1000.0).doc("cost of starting a run");
    s.add("branch_switch_cost", m.branchSwitchCost).range(0.0, 1000.0).doc("right branch change");
    s.add("min_run_px", m.minRunPx).range(0.0, 10000.0).unit("px").doc("shorter runs dropped");
    s.add("max_gap_px", m.maxGapPx).range(0.0, 10000.0).unit("px").doc("bridged gap");
    s.add("max_extend_px", m.maxExtendPx).range(0.0, 10000.0).unit("px").doc("end extension");
    s.add("support_px", m.supportPx).range(0.0, 100.0).unit("px").doc("extension support");
    s.add("max_node_extend_px", m.maxNodeExtendPx)
        .range(0.0, 10000.0)
        .unit("px")
        .doc("extension across a node");
    s.add("node_reach_px", m.nodeReachPx).range(0.0, 1000.0).unit("px").doc("near a node");
    s.add("unmeasured_min_px", m.unmeasuredMinPx)
        .range(0.0, 10000.0)
        .unit("px")
        .doc("unmeasured stretch drawn");
    s.add("unmeasured_clearance_px", m.unmeasuredClearancePx)
        .range(0.0, 1000.0)
        .unit("px")
        .doc("from measured points");
    s.add("unmeasured_min_contrast", m.unmeasuredMinContrast)
        .range(0.0, 1.0)
        .doc("fainter stretches not drawn");
    s.add("unmeasured_max_contrast", m.unmeasuredMaxContrast)
        .range(0.0, 1.0)
        .doc("darker lines not drawn");
    s.add("min_depth_mm", m.minDepthMm).range(0.0, 50.0).unit("mm").doc("candidate depth, least");
    s.add("max_depth_mm", m.maxDepthMm).range(0.0, 50.0).unit("mm").doc("candidate depth, most");
    s.add("min_run_depth_mm", m.minRunDepthMm).range(0.0, 50.0).unit("mm").doc("run depth");
    s.add("skin_smooth_px", m.skinSmoothPx).range(0.0, 1000.0).unit("px").doc("skin smoothing");
    s.add("depth_prior_conditioning", m.depthPriorConditioning)
        .range(0.0, 10.0)
        .doc("depth prior strength");
    s.add("depth_prior_min_conditioning", m.depthPriorMinConditioning)
        .range(0.0, 1.0)
        .doc("crossings that set the frame's vein depth");
    s.add("depth_prior_min_points", m.depthPriorMinPoints)
        .range(1, 100000)
        .doc("crossings needed for the frame's vein depth");
    s.add("depth_prior_mm", m.depthPriorMm)
        .range(0.0, 50.0)
        .unit("mm")
        .doc("vein depth without enough crossings");
    s.add("faint_min_conditioning", m.faintMinConditioning)
        .range(0.0, 1.0)
        .doc("faint runs along the epipolar lines dropped");
    s.add("faint_branch_contrast", m.faintBranchContrast)
        .range(0.0, 1.0)
        .doc("branches faint for that rule");

    auto& f = p.fit;
    s.add("segment_mm", f.segmentMm).range(0.5, 100.0).unit("mm").doc("spline segment");
    s.add("smoothness", f.smoothness).range(0.0, 100.0).doc("roughness penalty");
    s.add("outlier_sigmas", f.outlierSigmas).range(0.5, 50.0).doc("outlier threshold");
    s.add("min_outlier_mm", f.minOutlierMm).range(0.0, 50.0).unit("mm").doc("outlier floor");
    s.add("robust_iterations", f.robustIterations).range(0, 20).doc("reweighting passes");
    s.add("sample_mm", f.sampleMm).range(0.05, 10.0).unit("mm").doc("output spacing");
    s.add("radius_segment_mm", f.radiusSegmentMm).range(0.5, 500.0).unit("mm").doc("radius spline");
    s.add("width_scale", f.widthScale).range(0.1, 10.0).doc("radius = scale x width / 2");
    s.add("min_vein_mm", f.minVeinMm).range(0.0, 1000.0).unit("mm").doc("shorter veins dropped");
    s.add("min_vein_depth_mm", f.minVeinDepthMm).range(0.0, 50.0).unit("mm").doc("vein depth");

    auto& t = p.track;
    s.add("track_max_pairs", t.maxPairs).range(1, 8192).doc("pairs followed");
    s.add("track_levels", t.levels).range(0, 8).doc("pyramid levels");
    s.add("track_window_radius", t.windowRadius).range(1, 64).unit("px").doc("LK half window");
    s.add("track_iterations", t.iterations).range(1, 100).doc("LK iterations");
    s.add("track_epsilon_px", t.epsilonPx).range(0.0001, 10.0).unit("px").doc("LK convergence");
    s.add("track_max_epipolar_px", t.maxEpipolarPx).range(0.01, 100.0).unit("px").doc("epipolar");
    s.add("track_max_residual_mm", t.maxResidualMm).range(0.01, 100.0).unit("mm").doc("motion");
    s.add("track_min_surviving_share", t.minSurvivingShare).range(0.0, 1.0).doc("tracking fails");
    s.add("track_rekey_share", t.rekeyShare).range(0.0, 1.0).doc("then a new key frame");
    s.add("track_min_pairs", t.minPairs).range(1, 8192).doc("tracking fails below");
    s.add("track_max_frames", t.maxTrackedFrames).range(0, 100000).doc("then a full match");
    s.add("track_max_frames_off_scan", t.maxFramesOffScan)
        .range(0, 100000)
        .doc("then the 2D overlay");
}

} // namespace vl::config
