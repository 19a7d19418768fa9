// transfer_prior.h - the initial left -> right transfer, from the calibration and, when there
// is one, the skin scan (PriorSource in stereo_params.h). Built once per calibration or scan,
// not per frame.
//
//  - Plane: the plane through the point where the two optical axes converge, facing the rig
//    (perpendicular to the mean optical axis). The rig is built to converge on the hand, so this
//    is the plane-induced homography of "a hand at the working distance".
//  - SkinPlane / SkinSurface: the scanned skin sampled over the left view, moved veinDepthMm
//    below itself along its normals, fitted with a plane (the plane-induced homography of the
//    veins' mean plane) or a quadratic disparity surface.
#pragma once

#include "pipeline/base/expected.h"
#include "pipeline/stereo/stereo_geometry.h"
#include "pipeline/stereo/stereo_params.h"
#include "pipeline/stereo/transfer_model.h"
#include "pipeline/structured_light/skin_model.h"

namespace vl::stereo {

[[nodiscard]] TransferModel planePrior(const StereoGeometry& geometry, const PriorParams& params);

// Fails (ErrorKind::Failed) when the skin model covers too little of the left view to fit.
Expected<TransferModel> skinPrior(const StereoGeometry& geometry,
                                  const structured_light::SkinModel& skin,
                                  const PriorParams& params, int degree);

// The prior for `params.source`, falling back to planePrior without a usable skin model.
[[nodiscard]] TransferModel buildPrior(const StereoGeometry& geometry, const PriorParams& params,
                                       const structured_light::SkinModel* skin);

} // namespace vl::stereo
