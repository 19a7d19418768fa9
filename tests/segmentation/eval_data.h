// eval_data.h - loading the shared real data sets the segmentation is scored on.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace vl::segmentation::eval {

struct DriveImage {
    std::string name; // "21" .. "40", "01" .. "20"
    cv::Mat1b green;  // the green channel (vessels dark)
    cv::Mat1b fov;    // 0/255
    cv::Mat1b manual; // first observer, 0/255
    cv::Mat1b second; // second observer (test split only), else empty
};
// split: "training" (21-40) or "test" (01-20); empty when DRIVE is absent.
std::vector<DriveImage> loadDrive(const std::string& split);

struct NirImage {
    std::string name;
    cv::Mat1b gray;  // the channel conversion the segmentation uses (see nirToGray)
    cv::Mat1b lines; // the hand-drawn vein lines, 0/255
};
// split: "train", "val" or "all".
std::vector<NirImage> loadNirForearms(const std::string& split);
// The VeinCV images are NIR through a colour sensor (purple tint, unequal channels).
cv::Mat1b nirToGray(const cv::Mat& bgr);

// One view of a simulated capture directory (rendered by `veinlight simulate --kind hand`):
// the NIR frame and its ground truth from DIR/gt/.
struct SimView {
    std::string name; // "<dir name>/left"
    cv::Mat1b nir;
    cv::Mat1b hand;       // 0/255
    cv::Mat1b veins;      // visible veins, 0/255
    cv::Mat1b centreline; // 1-px true centrelines of the visible veins, 0/255
};
// Both views of frame 0 of a capture directory; empty when files are missing.
std::vector<SimView> loadSimCapture(const std::string& dir);

} // namespace vl::segmentation::eval
