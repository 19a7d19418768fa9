// camera_checks.h - what every camera backend must deliver, checked on real drivers.
#pragma once

#include "hal/core/camera.h"

namespace vl::test::hil {

// Captures `n` frames (each within 2 s) and checks: CV_8UC1 at the camera's size, strictly
// increasing sequence numbers and timestamps, timestamps on CLOCK_MONOTONIC in the recent past,
// and an image that is not flat (the test drivers draw patterns).
void expectFrames(hal::Camera& camera, int n);

} // namespace vl::test::hil
