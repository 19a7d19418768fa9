// stereo_params.h - every parameter of the 3D vein reconstruction (IAS paper section 3.2), with
// its default for the device: two 1280x1024 NIR cameras about 100 mm apart, 330-370 mm above
// the back of a hand. Lengths in the images are in pixels of the input images (or of the
// rectified pair, whose focal length is the mean of the two cameras'), 3D lengths in mm.
#pragma once

namespace vl::stereo {

// Where the initial left-right transfer (the paper's SURF homography) comes from.
enum class PriorSource {
    // The plane through the rig's convergence point, facing the cameras: calibration only.
    Plane,
    // The plane fitted to the scanned skin over the left view, moved `veinDepthMm` below it
    // (falls back to Plane without a skin model). The scan holds the table too: see
    // docs/stereo.md for why this loses to the per-point skin prior.
    SkinPlane,
    // A quadratic disparity surface fitted to the scanned skin `veinDepthMm` below it: follows
    // the dome of the hand (falls back to Plane without a skin model).
    SkinSurface,
};

// With a skin scan the matcher also gets a per-point prior: the disparity of a point veinDepthMm
// below the skin along each left point's ray (MatchPrior::disparity), which beats every
// transfer above where the scan reaches; the transfer serves the other points.
struct PriorParams {
    PriorSource source = PriorSource::Plane;
    // Used when the rig's optical axes do not converge in front of it (parallel cameras), mm.
    double workingDistanceMm = 350.0;
    // Veins lie this far below the skin (the middle of the 1-5 mm of hand veins), mm.
    double veinDepthMm = 2.5;
    // A left point whose skin is seen at more than this angle from its normal is a silhouette
    // edge, not a vein under the skin: never matched, degrees.
    double maxGrazingDeg = 70.0;
    // Skin nodes sampled per axis over the left view to fit the skin plane / surface.
    int skinSamples = 24;

    bool operator==(const PriorParams&) const = default;
};

struct MatchParams {
    // Round 0 (initial transfer): a candidate whose matching difference degree D (Eq. 4, px)
    // exceeds this is no match. Covers the hand's relief around a plane (about 2 px per mm).
    double initialMaxDifferencePx = 45.0;
    // ... and with the skin scan's per-point prior: the veins' depth range (1-5 mm) about the
    // assumed depth, and the scan's error, at about 2 px per mm.
    double skinMaxDifferencePx = 12.0;
    // Later rounds: D is limited to max(minDifferencePx, differenceSigmas x the robust spread
    // of the refined transfer's residuals). A vein 1-2 mm deeper or shallower than the frame's
    // others is 2-4 px of disparity off the refined transfer, and a poorly conditioned crossing
    // adds its centrelines' disagreement over the sine: on 38 simulated hands 6 / 8 / 9 / 12 px
    // gave within 1 mm 0.874 / 0.874 / 0.875 / 0.869 at completeness 0.488 / 0.494 / 0.496 /
    // 0.497; on the held-out 41-60, 6 / 9: 0.859 / 0.861, 0.477 / 0.482 (2026-12-24).
    double minDifferencePx = 9.0;
    double differenceSigmas = 4.0;
    // Without a skin prior the initial transfer is swept over +-sweepRangePx of disparity in
    // steps of sweepStepPx (at most the D limit, so that the steps overlap), px. 0 = no sweep.
    double sweepRangePx = 240.0;
    double sweepStepPx = 40.0;
    // Rounds of (match, refine the transfer from the matched points): 1 + refinements.
    int refinements = 2;
    // Directions: a candidate whose vein direction differs from the transferred one by more
    // than this is no match, degrees (the paper's cosine in the denominator of D).
    double maxAngleDeg = 35.0;
    // A point whose vein runs within this angle of its epipolar line is not matched directly:
    // the crossing of two nearly parallel lines is ill-conditioned (0.1 px across -> 0.6 px
    // along at 10 degrees). Its disparity is interpolated along the branch instead, degrees.
    double minEpipolarAngleDeg = 12.0;
    // Candidates per point kept for the segment-level screening (best D first).
    int maxCandidates = 6;
    // Segment-level screening (a Viterbi pass along each left branch): the disparity of a vein
    // changes slowly along it. Two points whose disparities differ by more than
    // breakPx + maxDisparitySlope x (their distance along the branch) cannot be one run (0.3 px
    // per px: a vein 45 degrees steep to the image plane at 350 mm with a 100 mm baseline);
    // within a run a change costs (delta / smoothPx)^2 per 2 px.
    double breakPx = 2.5;
    double maxDisparitySlope = 0.3;
    double smoothPx = 1.0;
    // Costs in units of an unmatched point: a candidate costs unmatchedCost x D / (the
    // round's D limit); starting a run costs runStartCost (so a run must be long to pay for
    // itself); changing to a right branch that does not meet the previous one costs
    // branchSwitchCost.
    double unmatchedCost = 1.0;
    double runStartCost = 6.0;
    double branchSwitchCost = 4.0;
    // Runs shorter than this are dropped: a short coincidence is how false veins start, px.
    double minRunPx = 24.0;
    // Unmatched stretches inside a branch are bridged by interpolating the disparity when they
    // are at most this long and the disparities on both sides agree (breakPx and the slope
    // above), px.
    double maxGapPx = 60.0;
    // A run is extended over the stretch along epipolar lines at its ends (no crossing to
    // measure there) by at most this, while the right view shows a centreline within supportPx
    // of where the extended point should be, px. The extension keeps the depth below the skin
    // of its anchor, and a vein diving near a junction leaves that by ~0.3 mm per 10 px: at
    // 90 px the ends of such veins lay 2 mm off (OracleHand one-view, seed 1 built with fused
    // multiply-adds: 94 % within 1 mm); 45 px keeps them within 1 mm at a completeness cost of
    // about 1 % on the oracle hands.
    double maxExtendPx = 45.0;
    double supportPx = 3.0;
    // A branch no run reached that leaves a node where a run ends (within nodeReachPx of the
    // node) is reconstructed over its stretch along the epipolar lines from that node, by at
    // most this, while the right view shows a centreline within supportPx of where the point
    // would be at the frame's vein depth (the depth prior's d0: no crossing measures one
    // there), px; 0 = not. Its first nodeReachPx may bend across the lines into the junction.
    // Needs the skin model. The frame's vein depth, not the run's at the node: a branch leaving
    // a junction does not keep its parent's depth (on 38 simulated hands the parent's depth
    // put most of these branches 0.5-1.2 mm too deep along the ray, and within 1 mm fell by
    // 0.004).
    // On 38 hands 0 / 45 / 90 / 150 px gave completeness 0.496 / 0.511 / 0.515 / 0.516 at
    // within 1 mm 0.875 / 0.874 / 0.874 / 0.874; on the held-out 41-60, 0 / 90: 0.482 / 0.495,
    // 0.861 / 0.854 (docs/stereo.md, 2026-12-24).
    double maxNodeExtendPx = 90.0;
    double nodeReachPx = 20.0;
    // What no run measures but the left view sees: a stretch of a left branch at least this long
    // with no match on it, more than unmeasuredClearancePx from every matched left point, where
    // the right view shows a centreline within supportPx of where the point would be at the
    // frame's vein depth, is placed at that depth along its rays (MatchResult::unmeasured): the
    // projector draws it where it is on the skin, in the colour of an unknown depth, and it is
    // no 3D measurement (veins.json keeps it apart). Its mean contrast must lie between
    // unmeasuredMinContrast and unmeasuredMaxContrast (the hand's silhouette against the
    // background is a far darker line than any vein), and the branches the segmenter left out
    // of its mask as faint (CenterlineBranch::faint) are not placed. The stretch's own contrast
    // is judged, not its branch's against faintBranchContrast as the runs are: a deep vein
    // fades along its branch, and of the stretches so found on branches whose mean falls below
    // 0.04 most lie on veins, while the segmenter's faint branches (vesselness 0.13-0.16, out
    // of the soft map) were false lines (38 hands, 2026-12-24).
    // Needs the skin model; 0 = not, px. Placed along its left rays, the stretch's drawn line
    // moves by about 1.1-1.2 projector px per millimetre its true depth differs from the frame's
    // (the simulated rig: projector 74 mm from the left camera, hand at 350 mm), against a band
    // drawn some 15 px wide, and the veins the cameras see lie within about a millimetre of that
    // depth; in 3D only 0.65 of its points lie within 1 mm of a vein, hence apart. On 38
    // simulated hands the true projector centreline drawn within 2 px rose 0.678 -> 0.757 with
    // 0.909 of the drawn pixels within 1 px of the footprint before and after (drawn 0.8 as
    // wide, VeinProjectionParams::unmeasuredWidthScale); held-out 41-60: 0.664 -> 0.718, 0.904
    // before and after (docs/stereo.md, 2026-12-24). With the stretch's own contrast judged
    // (at least 0.03) and drawn 0.6 as wide: 0.757 -> 0.766 at 0.909 -> 0.910; held-out 0.718
    // -> 0.747 at 0.904 -> 0.901 (stop 32; the 0.02 minimum: 0.777 / 0.906, held-out 0.765 /
    // 0.889).
    double unmeasuredMinPx = 20.0;
    double unmeasuredClearancePx = 3.0;
    double unmeasuredMinContrast = 0.03;
    double unmeasuredMaxContrast = 0.25;
    // With a skin model: a candidate whose point lies outside [minDepthMm, maxDepthMm] below
    // the skin along the left ray is no match, mm. A vein is under the skin: what lies on it
    // (creases, hairs, freckles, tendon shading) triangulates onto the skin and is refused.
    // The veins the cameras find lie within about 4 mm of the skin (deeper, their contrast is
    // below 5 % and the segmentation finds none: `CONTRAST=1 segmentation_eval sim`); 5 mm
    // along an oblique ray covers them, and what lies deeper is a wrong pairing. On 38
    // simulated hands (seeds 1-5, 11-40, 101-103) 9 -> 6 -> 5 -> 4 mm raised the share of
    // reconstructed points within 1 mm of a true vein 0.739 -> 0.752 -> 0.763 -> 0.778 at the
    // same completeness (0.27-0.28); 4 would cut into the true 3-4 mm veins on oblique rays.
    double minDepthMm = 0.5;
    double maxDepthMm = 5.0;
    // ... and a run whose median depth is less than this is dropped: the skin of the back of
    // the hand (epidermis and dermis) is about a millimetre thick and veins run beneath it, mm.
    double minRunDepthMm = 1.0;
    // Skin ranges are smoothed along each branch over this half-window before use (veins
    // follow the hand's shape, not its tendon ridges), px.
    double skinSmoothPx = 24.0;
    // With a skin model, the depth below the skin of a poorly conditioned crossing is pulled
    // towards the frame's vein depth. A vein at angle a to its epipolar line turns a lateral
    // disagreement e between the two views' centrelines into e / tan(a) of disparity: at 15
    // degrees a 0.5 px error is 1.9 px, about a millimetre of depth. The veins the cameras
    // see lie in a narrow band below the skin (their contrast falls as exp(-depth / 2 mm)), so
    // each measured depth d becomes d0 + w (d - d0) with w = c^2 / (c^2 + c0^2), c the sine of
    // that angle (PointMatch::conditioning) and c0 this; 0 = no prior. d0 is the median depth
    // of the frame's crossings at c >= depthPriorMinConditioning when there are at least
    // depthPriorMinPoints of them, else depthPriorMm (along the ray). On 38 simulated hands
    // (seeds 1-5, 11-40, 101-103; docs/stereo.md) c0 0 / 0.25 / 0.35 / 0.5 gave a mean share
    // of points within 1 mm of a true vein of 0.763 / 0.849 / 0.854 / 0.850; on the hands
    // rendered after the choice (41-60, 19 of them with veins) 0 / 0.35 gave 0.761 / 0.831.
    double depthPriorConditioning = 0.35;
    double depthPriorMinConditioning = 0.5;
    int depthPriorMinPoints = 10;
    double depthPriorMm = 2.0;
    // A run on a branch too faint for one view to call a vein (CenterlineBranch::faint, in
    // either view) stands on the other view's confirmation alone, and crossings along the
    // epipolar lines confirm no depth, so no depth gate can refuse it: such a run is dropped
    // when the median sine of its crossings' angle to the epipolar lines is below this (0 = no
    // test). On 38 simulated hands the three faint veins reconstructed were the two worst of
    // all (2.5 mm off, sines 0.25-0.27) and one 0.4 mm off at 0.83; 0.5 dropped those two and
    // an 8 mm vein 0.9 mm off (faint in the right view), and on the held-out hands 41-60 one
    // vein, 2.6 mm off.
    double faintMinConditioning = 0.5;
    // ... and for that rule a branch also counts as faint when its mean contrast
    // (CenterlineGraph::meanContrast) is below this, whatever the segmenter's own one-view gate
    // (CenterlineParams::minBranchContrast, lower once the skin scan's shading is divided out:
    // a vein the mask may show still needs its crossings to confirm a depth); 0 = the
    // segmenter's flag alone.
    double faintBranchContrast = 0.04;

    bool operator==(const MatchParams&) const = default;
};

struct FitParams {
    // The centreline is divided into segments of about this length; a cubic piece in each,
    // joined with continuous second derivatives (the paper's piecewise polynomial), mm.
    double segmentMm = 3.0;
    // Roughness penalty on the control points (0 = plain least squares).
    double smoothness = 0.02;
    // Residuals beyond this many robust sigmas (and at least `minOutlierMm`) are outliers.
    double outlierSigmas = 3.5;
    double minOutlierMm = 0.6;
    int robustIterations = 3;
    // Output points along each vein, mm.
    double sampleMm = 0.5;
    // Radius: smoother (the calibre changes slowly), segments of this length, mm.
    double radiusSegmentMm = 12.0;
    // The segmentation's width is measured at half the enhanced profile, which the scattering
    // blur widens: radius = widthScale * width / 2 (in mm at the vein's distance).
    double widthScale = 1.0;
    // Veins shorter than this after fitting are dropped, mm.
    double minVeinMm = 4.0;
    // With a skin model: a fitted vein whose median depth below the skin (along its normal,
    // the depth that is shown) is less than this is dropped, mm. The run gate of the matcher
    // (MatchParams::minRunDepthMm) sees only a run's measured points along the rays; the
    // interpolation and the ends the fit adds can still put a mark on the skin (a crease, a
    // tendon's edge) into the veins, and that lies on the skin, not a millimetre beneath it.
    double minVeinDepthMm = 0.9;

    bool operator==(const FitParams&) const = default;
};

struct TrackParams {
    // Pairs followed per frame (evenly spread over the matched points).
    int maxPairs = 240;
    // Pyramidal Lucas-Kanade: levels below the finest (the finest is 1/2 of the input).
    int levels = 3;
    int windowRadius = 7; // half window, pixels of each level
    int iterations = 12;
    double epsilonPx = 0.02;
    // A pair is kept while both points stay this close to each other's epipolar line, px.
    double maxEpipolarPx = 1.5;
    // ... and while the rigid motion of the whole explains it within this, mm.
    double maxResidualMm = 0.8;
    // Tracking fails (full match needed) below this share of surviving pairs, or after this
    // many tracked frames since the last full reconstruction.
    double minSurvivingShare = 0.4;
    // Below this share of the pairs fitting the motion, the frame becomes the tracker's new key
    // frame (the one LK compares with), 0 .. 1.
    double rekeyShare = 0.75;
    int minPairs = 24;
    int maxTrackedFrames = 30;
    // Once the hand has moved off its skin scan no full reconstruction can be made (the matcher
    // takes its depth range from the scan) until the next scan: the last one is then followed
    // for at most this many frames in a row (0 = the 2D overlay as soon as the hand moves).
    int maxFramesOffScan = 300;

    bool operator==(const TrackParams&) const = default;
};

struct StereoParams {
    PriorParams prior;
    MatchParams match;
    FitParams fit;
    TrackParams track;

    bool operator==(const StereoParams&) const = default;
};

} // namespace vl::stereo
