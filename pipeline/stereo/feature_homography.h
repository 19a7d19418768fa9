// feature_homography.h - the IAS paper's way to the initial homography: keypoints on the fused
// vein feature image of each view, matched by descriptor, a homography by RANSAC. SURF is
// non-free and absent from Debian's OpenCV; ORB, AKAZE and SIFT stand in. Kept to measure
// against the calibrated priors (transfer_prior.h, docs/stereo.md); the reconstructor does not
// use it per frame (it allocates, and it is slower and less reliable on vein images).
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/stereo/stereo_geometry.h"
#include "pipeline/stereo/transfer_model.h"

namespace vl::stereo {

enum class FeatureKind { Orb, Akaze, Sift };
[[nodiscard]] const char* featureKindName(FeatureKind kind);

// One view's feature image and how its pixels map to the input image:
// input = (x, y) * scale + offset.
struct FeatureImage {
    cv::Mat image; // CV_8UC1
    double scale = 1.0;
    cv::Point2d offset;
};

struct FeatureHomography {
    TransferModel transfer; // a homography in rectified pixels
    int leftKeypoints = 0, rightKeypoints = 0;
    int matches = 0; // after the ratio test
    int inliers = 0; // of the RANSAC homography
    double ms = 0;   // detection, description, matching and RANSAC
};

// The paper's fused vein feature image from a segmenter's feature images (same size, CV_32F):
// the vein similarity and the IUWT enhancement, each stretched to its 1st-99th percentile,
// averaged, as 8 bits.
void fuseVeinFeatures(const cv::Mat& similarity, const cv::Mat& enhancement, cv::Mat& out);

Expected<FeatureHomography> estimateFeatureHomography(const StereoGeometry& geometry,
                                                      FeatureKind kind, const FeatureImage& left,
                                                      const FeatureImage& right,
                                                      double ransacThresholdPx = 3.0);

} // namespace vl::stereo
