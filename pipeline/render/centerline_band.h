// centerline_band.h - the veins one view found, as bands along their centrelines: what the 2D
// overlay warps into the projector's frame.
//
// Why not the segmentation mask: the mask follows the vein's blurred shadow, which is wider than
// the vein (and at its ends and junctions wider still), so a warped mask spills over the vein's
// footprint on the skin. A band a fraction of each point's measured width along the fitted
// centreline stays on it: on 38 simulated hands, drawn through the scanned skin at 2 mm under it,
// 0.897 of the drawn pixels lie within 1 px of the footprint against 0.800 for the mask
// (docs/stereo.md, "In the daemon").
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/segmentation/centerline_graph.h"

namespace vl::render {

struct CenterlineBandParams {
    double widthScale = 0.6; // band width = widthScale x the point's measured vein width
    double minWidthPx = 2.0; // thinner bands are drawn this wide
};

// Draws the graph's branches, except the faint ones (too faint for one view to call a vein),
// as 255 into `band` (CV_8UC1 of the graph's image size, cleared first; created when it has
// another size or type, else reused: no allocation).
void drawCenterlineBand(const segmentation::CenterlineGraph& graph,
                        const CenterlineBandParams& params, cv::Mat1b& band);

} // namespace vl::render
