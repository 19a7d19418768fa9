// frame_composer.h - the live half of rendering: one 8-bit camera frame from a view's
// precomputed light maps, the light of this exposure, and sensor noise.
//
// Per frame: LED and room light weighted by this exposure's illumination (warped by a homography
// when the hand has moved), plus the projector frames that were on screen during the exposure
// (converted to the camera's spectral response, defocused, looked up at each pixel's projector
// coordinates), the lens blur, then exposure, gain, shot and read noise, row noise, black level,
// fixed-pattern offsets, rounding and clipping. Two passes over the image, row by row (the light
// and the horizontal blur; the vertical blur and the sensor), so that the memory traffic stays
// small. All buffers are allocated in the constructor;
// compose() allocates nothing. One composer per view: compose() is not reentrant.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "hal/sim/illumination.h"
#include "hal/sim/scene.h"
#include "hal/sim/view_maps.h"

namespace vl::sim {

struct ExposureRequest {
    double exposureS = 0.008;
    double gain = 2.0;
    double ambientScale = 1.0; // room light relative to the scene's (a lit lab for calibration)
    uint64_t noiseSeed = 1;    // same seed, same noise
    bool noise = true;         // false: the mean image (tests)
    // Homography taking a pixel of this frame to the pixel of the precomputed (rest) view, for
    // a moved hand; nullptr = no motion.
    const cv::Matx33d* warp = nullptr;
};

class FrameComposer {
public:
    FrameComposer(cv::Size cameraSize, cv::Size projectorSize);

    // `out` must be CV_8UC1 at the camera size (it is created if not, once).
    void compose(const ViewMaps& maps, const SensorParams& sensor, const ProjectorOptics& projector,
                 const Illumination& light, const ExposureRequest& request, cv::Mat& out);

private:
    // Separable Gaussian, radius <= 8, replicated borders.
    struct Kernel {
        std::array<float, 17> w{};
        int radius = 0;
        double sigma = -1;
        void set(double s);
    };
    // Projector frames of the exposure -> projector_ (defocused) and scatter_; false if none
    // showed an image (uniformProjector_ then holds the black level's light).
    bool projectorLight(const ProjectorOptics& projector, const Illumination& light);
    // All the light reaching row y of the sensor (before the lens blur) into r.
    void lightRow(const ViewMaps& maps, int y, float led, float amb, const ExposureRequest& request,
                  bool projector, float* r) const;
    // The projector's light on row y (its frames, or only its black level when `projector`
    // is false) added to r.
    void addProjectorLight(const ViewMaps& maps, int y, bool projector, float* r) const;
    // Whether the projector's light is warped with a moved hand. A flat frame (white, black, or
    // none) lights the hand evenly, so what the camera sees of it moves with the hand: the
    // white frames a scan's motion checks compare must show a move. Structured frames (stripes,
    // an overlay) keep the rest mapping: they stay put in the projector's frame, and warping
    // them would make a scan of a hand resting in a new place undecodable. (Neither is exact
    // for a displaced hand; the offline sequences re-render each pose.)
    [[nodiscard]] bool lightMovesWithHand(bool projector) const {
        return !projector || projectorFlat_;
    }
    void addProjectorRow(const ViewMaps& maps, int y, float* r) const;
    // Exposure, gain, noise, offsets, rounding for one row.
    void sensorRow(const ViewMaps& maps, const SensorParams& sensor, const ExposureRequest& request,
                   int y, const float* r, uint8_t* o);
    static void blur(cv::Mat& image, cv::Mat& tmp, const Kernel& kernel);

    cv::Size cam_, proj_;
    cv::Mat tmp_;  // camera size, CV_32F: the light after the horizontal lens blur
    cv::Mat rest_; // camera size, CV_32F: the rest light, when it gets warped
    std::vector<float> rowA_, rowB_;
    cv::Mat projector_, projTmp_;  // projector size, CV_32F
    cv::Mat scatter_, scatterTmp_; // half projector size: light scattered under the skin
    Kernel lens_, defocus_, scatterKernel_;
    std::vector<float> noise_;    // one row of standard normal samples
    double uniformProjector_ = 0; // projector level when every frame was dark
    bool projectorFlat_ = false;  // the exposure's projector image is one level everywhere
};

} // namespace vl::sim
