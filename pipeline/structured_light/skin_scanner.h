// skin_scanner.h - one skin scan from camera images to a skin model: what the daemon's worker
// runs on a completed scan, and what `veinlight process` runs on a capture.
//
//   SkinScanner scanner(rig, layout, params);          // once per calibration and layout
//   auto model = scanner.scan(leftImages, rightImages); // per scan, images in patternAt order
//   if (model) skin = *model;                          // shared_ptr<const SkinModel>
//   else log(model.error().message);                   // the old skin model stays
//
// The scanner owns the decoders, the reconstructor and their buffers: a scan of the same sizes
// allocates only its outputs (the cloud's growth, the model). It has no globals and takes no
// locks, so it may live on any one thread; decode(Left) and decode(Right) touch disjoint state
// and may run on two threads at once, followed by finish() on one of them. scan(..., 2) does
// that itself: the right view is decoded on a std::jthread scoped inside the call, and the
// reconstruction is split over two threads (the same result as one thread).
#pragma once

#include <memory>
#include <span>

#include <opencv2/core.hpp>

#include "pipeline/base/expected.h"
#include "pipeline/geometry/rig.h"
#include "pipeline/structured_light/decoded_view.h"
#include "pipeline/structured_light/gray_code_decoder.h"
#include "pipeline/structured_light/gray_code_pattern.h"
#include "pipeline/structured_light/skin_model.h"
#include "pipeline/structured_light/skin_model_builder.h"
#include "pipeline/structured_light/skin_reconstructor.h"
#include "pipeline/structured_light/structured_light_params.h"

namespace vl::structured_light {

enum class ScanView { Left, Right };

struct ScanReport {
    DecodeStats left, right;
    ReconstructionStats reconstruction;
    int modelNodes = 0;
    double decodeMs = 0; // both views (summed when decoded on two threads)
    double wallMs = 0;   // the whole scan() call, wall time (0 after decode() + finish())
    double reconstructMs = 0;
    double modelMs = 0;
};

class SkinScanner {
public:
    SkinScanner(const geometry::Rig& rig, const GrayCodeLayout& layout,
                const StructuredLightParams& params);

    // Allocates the decoders' and the reconstruction's buffers for the rig's cameras and writes
    // them once, so that the first scan - the one a clinician waits for after placing the hand -
    // runs as fast as the later ones instead of faulting its memory in page by page (on the build
    // machine: 98 ms instead of 250 ms; the later ones 75-80 ms). Takes about 0.3 s; the daemon
    // calls it at start, a one-off scan has nothing to gain. Views decoded before it and the
    // last cloud are discarded.
    void prepare();

    // The whole scan. Either span may be empty (that camera did not scan); images are CV_8UC1
    // in GrayCodeLayout::patternAt order. Bad input: wrong count, type or size, a view with no
    // lit pixel, a view that does not decode as this layout's patterns. `threads` 2: on two
    // threads (one when a thread cannot be started); the model is the same.
    Expected<std::shared_ptr<const SkinModel>>
    scan(std::span<const cv::Mat> left, std::span<const cv::Mat> right, int threads = 1);

    // The same in steps: decode each view (the two may run concurrently), then finish()
    // (its reconstruction on `threads` threads).
    Status decode(ScanView view, std::span<const cv::Mat> images);
    Expected<std::shared_ptr<const SkinModel>> finish(int threads = 1);

    // The last scan's cloud and figures (valid until the next scan).
    [[nodiscard]] const SkinCloud& cloud() const { return cloud_; }
    [[nodiscard]] const ScanReport& report() const { return report_; }
    [[nodiscard]] const DecodedView& decoded(ScanView view) const {
        return view == ScanView::Left ? left_ : right_;
    }
    // Whether the last decode() of `view` succeeded, i.e. decoded(view) is that scan's (after a
    // failed one it may still hold an older scan's).
    [[nodiscard]] bool viewDecoded(ScanView view) const {
        return view == ScanView::Left ? leftDecoded_ : rightDecoded_;
    }
    [[nodiscard]] const GrayCodeLayout& layout() const { return layout_; }

private:
    geometry::Rig rig_;
    GrayCodeLayout layout_;
    StructuredLightParams params_;
    GrayCodeDecoder leftDecoder_, rightDecoder_;
    SkinReconstructor reconstructor_;
    SkinModelBuilder modelBuilder_;
    DecodedView left_, right_;
    bool haveLeft_ = false, haveRight_ = false;       // decoded, not yet reconstructed
    bool leftDecoded_ = false, rightDecoded_ = false; // the last decode() of the view succeeded
    double leftMs_ = 0, rightMs_ = 0;
    SkinCloud cloud_;
    ScanReport report_;
};

} // namespace vl::structured_light
